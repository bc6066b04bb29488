// tipflow eval: the paper's results (§6, Figures 8-11) reproduced on the
// simulated tools. For each tool it records an exploration sequence, runs
// both detectors in paper and robust mode, estimates the tip from each and
// from the hand-labelled (true) tips, servos the tip with the estimate, and
// writes PNG figures and a table. Each step is this same executable run as a
// child process, so eval measures exactly what a user's commands do.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "eval_doc.hpp"
#include "options.hpp"
#include "tipflow/behaviour/plot.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

extern char** environ;

namespace tipflow::cli {
namespace {

namespace fs = std::filesystem;
namespace sio = tipflow::sequence_io;

fs::path self_exe() { return fs::read_symlink("/proc/self/exe"); }

// Runs `tipflow ARGS...` with output to `log`; returns the exit code.
int run_self(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> full = {self_exe().string()};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) throw std::runtime_error("cannot start " + full[0] + ": " + std::strerror(err));
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Pipeline {
  std::string key;    // file stem
  std::string label;  // for tables and legends
  std::string detector, mode;
};

const std::vector<Pipeline> kPipelines = {
    {"multiscale_robust", "multi-scale, robust", "multiscale", "robust"},
    {"edgemax_robust", "edge-max, robust", "edge-max", "robust"},
    {"multiscale_paper", "multi-scale, paper", "multiscale", "paper"},
    {"edgemax_paper", "edge-max, paper", "edge-max", "paper"},
};

struct ToolResult {
  std::string tool;
  double true_radius_px = NAN;
  std::map<std::string, double> error_mm, prediction_px, hit_rate, mean_scale_px;
  std::map<std::string, std::string> failure;
  double servo_pred_px = NAN, servo_pred_deg = NAN, servo_true_px = NAN, servo_true_deg = NAN;
  cv::Mat mean_patch;
};

Eigen::Vector2d project(const sio::Sequence& s, std::size_t i, const Eigen::Vector3d& p) {
  const Eigen::Vector4d c = s.frames[i].T_cam_hand * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  const Eigen::Vector3d q = s.camera.K * c.head<3>();
  return q.head<2>() / q.z();
}

class Evaluation {
 public:
  Evaluation(fs::path work, fs::path out, std::vector<std::string> graph_args)
      : work_(std::move(work)), out_(std::move(out)), graph_args_(std::move(graph_args)) {}

  ToolResult run_tool(const std::string& tool) {
    ToolResult r;
    r.tool = tool;
    tip_.reset();
    const fs::path dir = work_ / tool, seq_dir = dir / "sequence", log = dir / "log.txt";
    fs::create_directories(dir);
    std::ofstream(log, std::ios::trunc).close();
    step(tool, "recording the exploration",
         with_args({"run", "graphs/sim_explore.yaml", "--deterministic", "--no-status", "--arg", "tool=" + tool, "--arg",
                    "out=" + seq_dir.string()}),
         log);
    const sio::Sequence seq = sio::read_sequence(seq_dir, {.load_truth = true, .check_images = true});
    r.true_radius_px = mean_true_radius(seq);
    // Hand-labelled tips: the paper's baseline (Figure 8, left bar).
    write_labelled(seq, dir / "labelled.csv");
    estimate(r, "labelled", seq_dir, dir / "labelled.csv", dir, log, seq);
    for (const auto& p : kPipelines) {
      const fs::path csv = dir / (p.key + ".csv");
      if (run_self({"detect", seq_dir.string(), "--detector", p.detector, "--mode", p.mode, "--out", csv.string()}, log) != 0) {
        r.failure[p.key] = "detect failed (see " + log.string() + ")";
        continue;
      }
      score_detections(r, p.key, seq, csv);
      estimate(r, p.key, seq_dir, csv, dir, log, seq);
    }
    servo(r, dir, log);
    r.mean_patch = mean_tip_patch(seq, r, dir);
    return r;
  }

  void write_figures(const std::vector<ToolResult>& rs, const fs::path& doc) {
    fs::create_directories(out_);
    std::vector<std::string> tools;
    for (const auto& r : rs) tools.push_back(r.tool);
    auto series = [&](const std::string& key, const std::string& name, auto field, cv::Scalar c) {
      behaviour::BarSeries s{name, {}, c};
      for (const auto& r : rs) s.values.push_back(get(field(r), key));
      return s;
    };
    auto pred = [](const ToolResult& r) -> const std::map<std::string, double>& { return r.prediction_px; };
    auto err = [](const ToolResult& r) -> const std::map<std::string, double>& { return r.error_mm; };
    for (const char* mode : {"robust", "paper"}) {
      const std::string m = mode;
      behaviour::save_png((out_ / ("fig8_" + m + ".png")).string(),
                          behaviour::bar_chart("Figure 8: mean prediction error (" + m + " mode)", "pixels", tools,
                                               {series("labelled", "hand-labelled tips", pred, {40, 40, 40}),
                                                series("multiscale_" + m, "multi-scale detector", pred, {200, 120, 30}),
                                                series("edgemax_" + m, "edge-max detector", pred, {60, 60, 220})}));
      behaviour::save_png((out_ / ("estimate_error_" + m + ".png")).string(),
                          behaviour::bar_chart("3D tip error (" + m + " mode)", "mm", tools,
                                               {series("labelled", "hand-labelled tips", err, {40, 40, 40}),
                                                series("multiscale_" + m, "multi-scale detector", err, {200, 120, 30}),
                                                series("edgemax_" + m, "edge-max detector", err, {60, 60, 220})}));
    }
    behaviour::BarSeries det{"mean detected scale (multi-scale, robust)", {}, {200, 120, 30}};
    behaviour::BarSeries det_paper{"mean detected scale (multi-scale, paper)", {}, {230, 190, 120}};
    behaviour::BarSeries truth{"true tip radius", {}, {40, 40, 40}};
    for (const auto& r : rs) {
      det.values.push_back(get(r.mean_scale_px, "multiscale_robust"));
      det_paper.values.push_back(get(r.mean_scale_px, "multiscale_paper"));
      truth.values.push_back(r.true_radius_px);
    }
    behaviour::save_png((out_ / "fig9.png").string(),
                        behaviour::bar_chart("Figure 9: detected tip scale", "pixels", tools, {truth, det, det_paper}));
    behaviour::BarSeries pp{"position vs predicted tip (px)", {}, {20, 20, 20}}, tp{"position vs true tip (px)", {}, {170, 170, 170}};
    behaviour::BarSeries po{"orientation vs predicted (deg)", {}, {30, 90, 200}}, to{"orientation vs true (deg)", {}, {150, 190, 240}};
    for (const auto& r : rs) {
      pp.values.push_back(r.servo_pred_px);
      tp.values.push_back(r.servo_true_px);
      po.values.push_back(r.servo_pred_deg);
      to.values.push_back(r.servo_true_deg);
    }
    behaviour::save_png((out_ / "fig11.png").string(),
                        behaviour::bar_chart("Figure 11: controller error", "px | deg", tools, {pp, tp, po, to}));
    write_patches(rs);
    write_table(rs, doc);
  }

 private:
  std::vector<std::string> with_args(std::vector<std::string> a) const {
    a.insert(a.end(), graph_args_.begin(), graph_args_.end());
    return a;
  }

  static double get(const std::map<std::string, double>& m, const std::string& k) {
    auto it = m.find(k);
    return it == m.end() ? NAN : it->second;
  }

  static void step(const std::string& tool, const std::string& what, const std::vector<std::string>& args,
                   const fs::path& log) {
    std::cerr << "tipflow eval: " << tool << ": " << what << "\n";
    if (run_self(args, log) != 0) throw std::runtime_error(tool + ": " + what + " failed; see " + log.string());
  }

  static double mean_true_radius(const sio::Sequence& s) {
    double sum = 0;
    int n = 0;
    for (const auto& f : s.frames)
      if (f.truth_tip_radius_px) {
        sum += *f.truth_tip_radius_px;
        ++n;
      }
    return n ? sum / n : NAN;
  }

  static void write_labelled(const sio::Sequence& s, const fs::path& csv) {
    std::vector<sio::FrameDetections> d;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto& f = s.frames[i];
      if (!f.truth_tip_px) continue;
      d.push_back({static_cast<int>(i), {{static_cast<int>(i), f.truth_tip_px->x(), f.truth_tip_px->y(),
                                          f.truth_tip_radius_px, 1.0}}});
    }
    sio::write_detections(csv, d);
  }

  // Hit rate of the first candidate and its mean scale, against the truth.
  static void score_detections(ToolResult& r, const std::string& key, const sio::Sequence& s, const fs::path& csv) {
    const auto d = sio::read_detections(csv, s.frames.size());
    int visible = 0, hits = 0, scaled = 0;
    double scale_sum = 0;
    std::map<int, const sio::DetectionRow*> best;
    for (const auto& f : d) best[f.frame] = &f.best();
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto& f = s.frames[i];
      if (!f.truth_tip_px) continue;
      ++visible;
      auto it = best.find(static_cast<int>(i));
      if (it == best.end()) continue;
      const double radius = f.truth_tip_radius_px.value_or(0);
      if ((Eigen::Vector2d(it->second->u, it->second->v) - *f.truth_tip_px).norm() <= std::max(10.0, 1.5 * radius)) ++hits;
      if (it->second->scale_px) {
        scale_sum += *it->second->scale_px;
        ++scaled;
      }
    }
    r.hit_rate[key] = visible ? double(hits) / visible : NAN;
    if (scaled) r.mean_scale_px[key] = scale_sum / scaled;
  }

  void estimate(ToolResult& r, const std::string& key, const fs::path& seq_dir, const fs::path& csv, const fs::path& dir,
                const fs::path& log, const sio::Sequence& seq) {
    const fs::path out = dir / (key + "_estimate.yaml");
    fs::remove(out);
    if (run_self({"estimate", seq_dir.string(), "--detections", csv.string(), "--out", out.string()}, log) != 0 ||
        !fs::exists(out)) {
      r.failure[key] = "no estimate: too few consistent detections";
      return;
    }
    const Eigen::Vector3d tip = sio::read_estimate(out).tip_hand;
    if (seq.truth.tip_hand) r.error_mm[key] = (tip - *seq.truth.tip_hand).norm() * 1000;
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < seq.frames.size(); ++i)
      if (seq.frames[i].truth_tip_px) {
        sum += (project(seq, i, tip) - *seq.frames[i].truth_tip_px).norm();
        ++n;
      }
    r.prediction_px[key] = n ? sum / n : NAN;
    if (key == "multiscale_robust") tip_ = tip;
  }

  void servo(ToolResult& r, const fs::path& dir, const fs::path& log) {
    const fs::path report = dir / "demo";
    if (run_self(with_args({"run", "graphs/sim_demo.yaml", "--deterministic", "--no-status", "--arg", "tool=" + r.tool,
                            "--arg", "report=" + report.string()}),
                 log) != 0) {
      r.failure["servo"] = "the demo failed (see " + log.string() + ")";
      return;
    }
    const YAML::Node y = YAML::LoadFile((report / ("report_" + r.tool + ".yaml")).string());
    r.servo_pred_px = y["servo_predicted_px"].as<double>();
    r.servo_pred_deg = y["servo_predicted_deg"].as<double>();
    r.servo_true_px = y["servo_true_px"].as<double>();
    r.servo_true_deg = y["servo_true_deg"].as<double>();
  }

  // Figure 10: patches centred on the predicted tip, scaled by the true
  // projected radius and rotated so the tool points up, then averaged.
  cv::Mat mean_tip_patch(const sio::Sequence& s, const ToolResult& r, const fs::path&) {
    constexpr int kSize = 64;
    cv::Mat sum(kSize, kSize, CV_64FC3, cv::Scalar::all(0));
    int n = 0;
    const Eigen::Vector3d tip = tip_.value_or(s.truth.tip_hand.value_or(Eigen::Vector3d::Zero()));
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto& f = s.frames[i];
      if (!f.truth_tip_radius_px) continue;
      const Eigen::Vector2d c = project(s, i, tip), palm = project(s, i, Eigen::Vector3d::Zero());
      const double angle = std::atan2(c.y() - palm.y(), c.x() - palm.x()) * 180 / M_PI;
      const double radius = std::max(2.0, *f.truth_tip_radius_px);
      cv::Mat img = s.load_image(i);
      if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
      // The tip disc fills the middle half of the patch; the tool points up.
      cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(c.x(), c.y()), angle + 90, kSize / (4.0 * radius));
      M.at<double>(0, 2) += kSize / 2.0 - c.x();
      M.at<double>(1, 2) += kSize / 2.0 - c.y();
      cv::Mat patch;
      cv::warpAffine(img, patch, M, {kSize, kSize}, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      cv::Mat p64;
      patch.convertTo(p64, CV_64FC3);
      sum += p64;
      ++n;
    }
    (void)r;
    cv::Mat mean;
    if (n) cv::Mat(sum / n).convertTo(mean, CV_8UC3);
    return mean;
  }

  void write_patches(const std::vector<ToolResult>& rs) {
    std::vector<cv::Mat> row;
    for (const auto& r : rs) {
      if (r.mean_patch.empty()) continue;
      cv::Mat big;
      cv::resize(r.mean_patch, big, {192, 192}, 0, 0, cv::INTER_NEAREST);
      cv::Mat framed(232, 200, CV_8UC3, cv::Scalar::all(255));
      big.copyTo(framed(cv::Rect(4, 4, 192, 192)));
      cv::putText(framed, r.tool, {10, 222}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {40, 40, 40}, 1, cv::LINE_AA);
      row.push_back(framed);
    }
    if (row.empty()) return;
    cv::Mat mosaic;
    cv::hconcat(row, mosaic);
    behaviour::save_png((out_ / "fig10.png").string(), mosaic);
  }

  void write_table(const std::vector<ToolResult>& rs, const fs::path& doc) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(1);
    auto cell = [&](double v, const char* unit = "") {
      std::ostringstream c;
      c << std::fixed << std::setprecision(1);
      if (std::isfinite(v)) c << v << unit;
      else c << "—";
      return c.str();
    };
    os << "| tool | pipeline | first-candidate hits | mean scale (px) | true radius (px) | 3D error (mm) | mean prediction error (px) |\n";
    os << "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : rs) {
      os << "| " << r.tool << " | hand-labelled tips | — | — | " << cell(r.true_radius_px) << " | " << cell(get(r.error_mm, "labelled"))
         << " | " << cell(get(r.prediction_px, "labelled")) << " |\n";
      for (const auto& p : kPipelines) {
        os << "| " << r.tool << " | " << p.label << " | " << cell(100 * get(r.hit_rate, p.key), " %") << " | "
           << cell(get(r.mean_scale_px, p.key)) << " | " << cell(r.true_radius_px) << " | " << cell(get(r.error_mm, p.key))
           << " | " << cell(get(r.prediction_px, p.key));
        // Figure 8's measure of the pipeline: its prediction error over the
        // same estimator's fed the labelled tips (the target is at most 2x).
        const double pred = get(r.prediction_px, p.key), labelled = get(r.prediction_px, "labelled");
        if (std::isfinite(pred) && std::isfinite(labelled) && labelled > 0) {
          std::ostringstream ratio;
          ratio << std::fixed << std::setprecision(2) << pred / labelled;
          os << " (" << ratio.str() << "× labelled)";
        }
        if (auto f = r.failure.find(p.key); f != r.failure.end()) os << " (" << f->second << ")";
        os << " |\n";
      }
    }
    os << "\n| tool | servo error vs predicted tip | servo error vs true tip |\n| --- | --- | --- |\n";
    for (const auto& r : rs)
      os << "| " << r.tool << " | " << cell(r.servo_pred_px, " px") << ", " << cell(r.servo_pred_deg, "°") << " | "
         << cell(r.servo_true_px, " px") << ", " << cell(r.servo_true_deg, "°") << " |\n";
    std::ostringstream generated;
    generated << "# Results\n\nGenerated by `build/bin/tipflow eval` (do not edit the tables by hand; re-run it; "
              << "the sections after them are written by hand, and a re-run keeps them). Figures are in `"
              << out_.string() << "/`.\n\nA *hit* is a first candidate within max(10 px, 1.5 × tip radius) of the "
              << "true tip. The prediction error is the mean distance between the estimated tip projected into each "
              << "frame and the true tip (Figure 8); beside it, its ratio to the labelled tips' error.\n\n"
              << os.str();
    std::string old_doc;
    if (std::ifstream in(doc); in) old_doc.assign(std::istreambuf_iterator<char>(in), {});
    // Written beside it and renamed over it: a failed write leaves the old
    // document, hand-written sections and all.
    const fs::path tmp = doc.string() + ".tmp";
    {
      std::ofstream out(tmp);
      out << results_doc(generated.str(), old_doc);
      out.close();
      if (!out) throw std::runtime_error("cannot write " + tmp.string());
    }
    fs::rename(tmp, doc);
    std::cerr << "tipflow eval: wrote " << doc.string()
              << (written_by_hand(old_doc).empty() ? "" : ", keeping its hand-written sections") << "\n";
  }

  fs::path work_, out_;
  std::vector<std::string> graph_args_;
  std::optional<Eigen::Vector3d> tip_;
};

int cmd_eval(const Args& args) {
  po::options_description desc("tipflow eval options");
  desc.add_options()("help,h", "show this help")(
      "tools", po::value<std::string>()->default_value("bottle,cup,brush,screwdriver"), "comma-separated simulated tools")(
      "work", po::value<std::string>()->default_value("out/eval"), "working directory for sequences and logs")(
      "figures", po::value<std::string>()->default_value("docs/results"), "directory for the PNG figures")(
      "doc", po::value<std::string>()->default_value("docs/results.md"), "the results table (Markdown)")(
      "calib-deg", po::value<double>()->default_value(0.5),
      "kinematic calibration bias of the reported hand pose (deg), as a real robot has (Figure 8's left bar)")(
      "jitter-deg", po::value<double>()->default_value(0.2), "per-frame jitter of the reported hand pose (deg)")(
      "arg", po::value<std::vector<std::string>>()->composing(), "extra graph argument NAME=VALUE for the sim graphs");
  po::variables_map vm;
  if (!parse(args, desc, {}, vm,
             "tipflow eval [--tools bottle,cup,brush,screwdriver] [--figures docs/results] [--doc docs/results.md]\n"
             "Run from the repository root: it uses graphs/sim_explore.yaml and graphs/sim_demo.yaml."))
    return 0;
  std::vector<std::string> graph_args = {"--arg", "calib_deg=" + std::to_string(vm["calib-deg"].as<double>()), "--arg",
                                        "jitter_deg=" + std::to_string(vm["jitter-deg"].as<double>())};
  if (vm.count("arg"))
    for (const auto& a : vm["arg"].as<std::vector<std::string>>()) graph_args.insert(graph_args.end(), {"--arg", a});
  for (const char* g : {"graphs/sim_explore.yaml", "graphs/sim_demo.yaml"})
    if (!fs::exists(g)) throw std::runtime_error(std::string("cannot find ") + g + "; run tipflow eval from the repository root");
  Evaluation ev(vm["work"].as<std::string>(), vm["figures"].as<std::string>(), graph_args);
  std::vector<ToolResult> results;
  std::stringstream tools(vm["tools"].as<std::string>());
  for (std::string t; std::getline(tools, t, ',');)
    if (!t.empty()) results.push_back(ev.run_tool(t));
  ev.write_figures(results, vm["doc"].as<std::string>());
  return 0;
}

}  // namespace

TIPFLOW_CLI_COMMAND("eval", "reproduce the paper's Figures 8-11 on the simulated tools", cmd_eval, 90)

}  // namespace tipflow::cli
