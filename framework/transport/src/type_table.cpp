#include "type_table.hpp"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <cstring>
#include <mutex>
#include <type_traits>
#include <vector>

#include "message_list.hpp"
#include "tipflow_msgsPubSubTypes.h"

namespace tipflow::transport {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Received images are recycled: constructing a msg::Image clears its whole
// 3.6 MB buffer, which would cost more than the transfer itself.
class ImagePool : public std::enable_shared_from_this<ImagePool> {
 public:
  std::shared_ptr<msg::Image> get() {
    msg::Image* p = nullptr;
    {
      std::lock_guard lk(m_);
      if (!free_.empty()) {
        p = free_.back();
        free_.pop_back();
      }
    }
    if (!p) p = new msg::Image();
    return std::shared_ptr<msg::Image>(p, [self = shared_from_this()](msg::Image* q) { self->put(q); });
  }
  ~ImagePool() {
    for (auto* p : free_) delete p;
  }

 private:
  void put(msg::Image* p) {
    std::lock_guard lk(m_);
    if (free_.size() < 8) free_.push_back(p);
    else delete p;
  }
  std::mutex m_;
  std::vector<msg::Image*> free_;
};

std::shared_ptr<ImagePool>& image_pool() {
  static auto pool = std::make_shared<ImagePool>();
  return pool;
}

// Every field but the pixels, between Image and CompactImage (whose fields
// have the same names) in either direction.
template <class From, class To>
void copy_header(const From& s, To& d) {
  d.stamp(s.stamp());
  d.seq(s.seq());
  d.frame_id(s.frame_id());
  d.width(s.width());
  d.height(s.height());
  d.encoding(s.encoding());
  d.step(s.step());
  d.K(s.K());
}

// Copies the header and the used bytes only; false if the size is corrupt.
bool copy_image(const msg::Image& s, msg::Image& d) {
  if (s.data_size() > s.data().size()) return false;
  copy_header(s, d);
  d.data_size(s.data_size());
  std::memcpy(d.data().data(), s.data().data(), s.data_size());
  return true;
}

bool write_image(DataWriter& w, const AnyMessage& m) {
  const auto& src = *static_cast<const msg::Image*>(m.ptr.get());
  void* sample = nullptr;
  if (!ok(w.loan_sample(sample))) return w.write(const_cast<msg::Image*>(&src));
  if (!copy_image(src, *static_cast<msg::Image*>(sample)) || !w.write(sample)) {
    w.discard_loan(sample);
    return false;
  }
  return true;
}

AnyMessage take_image(DataReader& r) {
  LoanableSequence<msg::Image> data;
  SampleInfoSeq infos;
  while (ok(r.take(data, infos, 1))) {
    std::shared_ptr<msg::Image> out;
    if (infos[0].valid_data) {
      out = image_pool()->get();
      // A data-shared sample may be overwritten by a fast writer while we
      // copy it: check after copying and drop it rather than pass it garbled.
      if (!copy_image(data[0], *out) || !r.is_sample_valid(&data[0], &infos[0])) out.reset();
    }
    r.return_loan(data, infos);
    if (out) return make_any<msg::Image>(std::move(out));
  }
  return {};
}

// --- the compact form: an Image on an edge without data-sharing ---------
//
// Both sides keep one CompactImage per thread whose byte vector keeps its
// capacity, so that after the first image neither allocates: the writer
// copies the used bytes in and Fast DDS serialises them; the reader's take
// deserialises into it and the bytes are copied into a recycled Image.

bool write_compact_image(DataWriter& w, const AnyMessage& m) {
  const auto& src = *static_cast<const msg::Image*>(m.ptr.get());
  if (src.data_size() > src.data().size()) return false;  // corrupt: nothing sensible to send
  thread_local msg::CompactImage out;
  copy_header(src, out);
  out.data().assign(src.data().data(), src.data().data() + src.data_size());
  return w.write(&out);
}

AnyMessage take_compact_image(DataReader& r) {
  thread_local msg::CompactImage in;
  SampleInfo info;
  while (ok(r.take_next_sample(&in, &info))) {
    if (!info.valid_data) continue;
    std::shared_ptr<msg::Image> out = image_pool()->get();
    // The IDL bounds the sequence, but a foreign writer need not respect
    // the bound: never copy beyond Image's capacity.
    if (in.data().size() > out->data().size()) continue;
    copy_header(in, *out);
    out->data_size(static_cast<std::uint32_t>(in.data().size()));
    std::memcpy(out->data().data(), in.data().data(), in.data().size());
    return make_any<msg::Image>(std::move(out));
  }
  return {};
}

template <class T>
bool write_value(DataWriter& w, const AnyMessage& m) {
  return w.write(const_cast<void*>(m.ptr.get()));  // DataWriter::write(void*) returns bool
}

// Takes into a per-thread scratch value and allocates the message only for
// a valid sample: a drain ends with a take that finds nothing, and that one
// should not cost an allocation.
template <class T>
AnyMessage take_value(DataReader& r) {
  thread_local T scratch;
  SampleInfo info;
  while (ok(r.take_next_sample(&scratch, &info)))
    if (info.valid_data) return make_any<T>(std::make_shared<T>(std::move(scratch)));
  return {};
}

template <class T, class PubSub>
TypeOps value_ops(bool plain) {
  return {MessageTraits<T>::name, MessageTraits<T>::version, plain, []() -> TopicDataType* { return new PubSub(); },
          &write_value<T>, &take_value<T>};
}

// CompactImage is Image on the wire, so it carries Image's name and version.
constexpr TypeOps kCompactImage{MessageTraits<msg::Image>::name,
                                MessageTraits<msg::Image>::version,
                                false,
                                []() -> TopicDataType* { return new msg::CompactImagePubSubType(); },
                                &write_compact_image,
                                &take_compact_image,
                                "tipflow::msg::CompactImage"};

const std::vector<TypeOps>& table() {
  static const std::vector<TypeOps> t = [] {
    std::vector<TypeOps> v;
    v.push_back({MessageTraits<msg::Image>::name, MessageTraits<msg::Image>::version, true,
                 []() -> TopicDataType* { return new msg::ImagePubSubType(); }, &write_image, &take_image, {},
                 &kCompactImage});
#define TIPFLOW_DDS_VALUE_OPS(Type) \
  if constexpr (!std::is_same_v<msg::Type, msg::Image>) v.push_back(value_ops<msg::Type, msg::Type##PubSubType>(false));
    TIPFLOW_DDS_MESSAGES(TIPFLOW_DDS_VALUE_OPS)
#undef TIPFLOW_DDS_VALUE_OPS
    return v;
  }();
  return t;
}

}  // namespace

const TypeOps* find_type(std::string_view name) {
  for (const auto& t : table())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace tipflow::transport
