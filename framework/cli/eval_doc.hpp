#pragma once
// tipflow eval rewrites docs/results.md: its title, notes and tables are
// generated, and the sections after them ("## ..." headings) are written by
// hand. A re-run keeps those.
#include <string>

namespace tipflow::cli {

// The hand-written part of an earlier results document: everything from its
// first line that starts a "## " section; empty when it has none.
inline std::string written_by_hand(const std::string& old_doc) {
  const auto at = old_doc.rfind("## ", 0) == 0 ? 0 : old_doc.find("\n## ");
  if (at == std::string::npos) return {};
  return old_doc.substr(at == 0 ? 0 : at + 1);
}

// The generated part, then the earlier document's hand-written sections.
inline std::string results_doc(std::string generated, const std::string& old_doc) {
  const std::string kept = written_by_hand(old_doc);
  if (kept.empty()) return generated;
  while (!generated.empty() && generated.back() == '\n') generated.pop_back();
  return generated + "\n\n" + kept;
}

}  // namespace tipflow::cli
