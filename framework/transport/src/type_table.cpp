#include "type_table.hpp"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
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

// Copies the header and the used bytes only; false if the size is corrupt.
bool copy_image(const msg::Image& s, msg::Image& d) {
  if (s.data_size() > s.data().size()) return false;
  d.stamp(s.stamp());
  d.seq(s.seq());
  d.frame_id(s.frame_id());
  d.width(s.width());
  d.height(s.height());
  d.encoding(s.encoding());
  d.step(s.step());
  d.K(s.K());
  d.data_size(s.data_size());
  std::memcpy(d.data().data(), s.data().data(), s.data_size());
  return true;
}

// Every field but the pixels, as the constructor sets them: a component
// filling a loaned image finds no header of an earlier one.
void clear_image_header(void* sample) {
  auto& m = *static_cast<msg::Image*>(sample);
  m.stamp(msg::Time());
  m.seq(0);
  m.frame_id(std::array<char, 32>{});
  m.width(0);
  m.height(0);
  m.encoding(0);
  m.step(0);
  m.K(std::array<double, 9>{});
  m.data_size(0);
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

// Whether image q still has the header an image had when it was taken: a
// writer that reused its sample cleared the header (as it loaned it) and
// then wrote another image's there.
bool same_image(const msg::Image& q, std::uint64_t seq, const msg::Time& stamp) {
  return q.seq() == seq && q.stamp() == stamp;
}

// The message for a sample Fast DDS has just loaned: the image in place
// (`in_place` set) when `reads` is set, still reads in place, and the
// writer's pool can be mapped here; else copied out into a recycled image.
// Empty for a sample the writer already reused (dropped, its sequence
// number then missing from what the reader took) or with a corrupt size.
AnyMessage image_from_loan(DataReader& r, const msg::Image& im, const SampleInfo& si,
                           const std::shared_ptr<InPlaceReads>& reads, bool& in_place) {
  // The header first, then the check that the sample is still the one
  // taken: a reuse in between shows as invalid, not as another image's
  // header noted for this one.
  const std::uint64_t seq = im.seq();
  const msg::Time stamp = im.stamp();
  if (im.data_size() > im.data().size() || !r.is_sample_valid(&im, &si)) return {};
  if (reads && !reads->copying()) {
    if (auto seg = reads->segment(si.sample_identity.writer_guid(), &im, sizeof(msg::Image))) {
      const auto* mine = reinterpret_cast<const msg::Image*>(seg->ours + (reinterpret_cast<const char*>(&im) - seg->theirs));
      // The same header through both mappings, or it is not the same sample.
      if (same_image(*mine, seq, stamp) && mine->data_size() == im.data_size()) {
        reads->handed_out();
        in_place = true;
        std::shared_ptr<const msg::Image> view(mine, [seg, reads, seq, stamp](const msg::Image* q) {
          reads->let_go(same_image(*q, seq, stamp));
        });
        return make_any<msg::Image>(std::move(view));
      }
    }
  }
  std::shared_ptr<msg::Image> out = image_pool()->get();
  // A fast writer may reuse the sample while we copy it: checked again after.
  if (!copy_image(im, *out) || !r.is_sample_valid(&im, &si)) return {};
  return make_any<msg::Image>(std::move(out));
}

AnyMessage take_image_loaned(DataReader& r, SampleInfo& info, const std::shared_ptr<InPlaceReads>& reads,
                             bool& in_place) {
  LoanableSequence<msg::Image> data;
  SampleInfoSeq infos;
  in_place = false;
  while (ok(r.take(data, infos, 1))) {
    AnyMessage out;
    if (infos[0].valid_data) out = image_from_loan(r, data[0], infos[0], reads, in_place);
    if (out) info = infos[0];
    r.return_loan(data, infos);
    if (out) return out;
  }
  return {};
}

AnyMessage take_image(DataReader& r, SampleInfo& info) {
  bool in_place = false;  // never, without `reads`
  return take_image_loaned(r, info, nullptr, in_place);
}

}  // namespace

// --- the compact form: an Image on an edge without data-sharing ---------

// CompactImage on the wire, msg::Image in memory: the image's header and
// used bytes are serialised straight from the msg::Image, in the generated
// CompactImage's CDR layout, and deserialised straight into a recycled one,
// with no intermediate CompactImage (two fewer copies of the pixels). The
// wire bytes equal the generated type's; the transport's tests compare them.
bool ImageAsCompactType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto& im = *static_cast<const msg::Image*>(data);
  if (im.data_size() > im.data().size()) return false;  // corrupt: nothing sensible to send
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->max_size);
  eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  payload->encapsulation = ser.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
  try {
    ser.serialize_encapsulation();
    // Field by field as CompactImage::serialize; the pixels as its
    // sequence<octet>: a 32-bit length, then the bytes.
    ser << im.stamp() << im.seq() << im.frame_id() << im.width() << im.height() << im.encoding() << im.step() << im.K();
    ser << static_cast<std::int32_t>(im.data_size());
    ser.serializeArray(im.data().data(), im.data_size());
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
  payload->length = static_cast<std::uint32_t>(ser.getSerializedDataLength());
  return true;
}

bool ImageAsCompactType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto& im = *static_cast<msg::Image*>(data);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
  eprosima::fastcdr::Cdr deser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    deser.read_encapsulation();
    payload->encapsulation = deser.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
    deser >> im.stamp() >> im.seq() >> im.frame_id() >> im.width() >> im.height() >> im.encoding() >> im.step() >> im.K();
    std::uint32_t n = 0;
    deser >> n;
    // The IDL bounds the sequence by Image's capacity, but a foreign
    // writer need not respect the bound: never write past the buffer.
    if (n > im.data().size()) return false;
    deser.deserializeArray(im.data().data(), n);
    im.data_size(n);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
  return true;
}

std::function<std::uint32_t()> ImageAsCompactType::getSerializedSizeProvider(void* data) {
  return [data]() -> std::uint32_t {
    // Everything before the pixels (and the sequence's length), then the pixels.
    static const auto header = static_cast<std::uint32_t>(msg::CompactImage::getCdrSerializedSize(msg::CompactImage()));
    return header + 4u /* encapsulation */ + static_cast<const msg::Image*>(data)->data_size();
  };
}

void* ImageAsCompactType::createData() { return new msg::Image(); }

void ImageAsCompactType::deleteData(void* data) { delete static_cast<msg::Image*>(data); }

namespace {

bool write_compact_image(DataWriter& w, const AnyMessage& m) {
  return w.write(const_cast<void*>(m.ptr.get()));  // serialised by ImageAsCompactType
}

AnyMessage take_compact_image(DataReader& r, SampleInfo& info) {
  while (true) {
    std::shared_ptr<msg::Image> out = image_pool()->get();
    if (!ok(r.take_next_sample(out.get(), &info))) return {};
    if (info.valid_data) return make_any<msg::Image>(std::move(out));
  }
}

template <class T>
bool write_value(DataWriter& w, const AnyMessage& m) {
  return w.write(const_cast<void*>(m.ptr.get()));  // DataWriter::write(void*) returns bool
}

// Takes into a per-thread scratch value and allocates the message only for
// a valid sample: a drain ends with a take that finds nothing, and that one
// should not cost an allocation.
template <class T>
AnyMessage take_value(DataReader& r, SampleInfo& info) {
  thread_local T scratch;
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
                                []() -> TopicDataType* { return new ImageAsCompactType(); },
                                &write_compact_image,
                                &take_compact_image,
                                "tipflow::msg::CompactImage"};

const std::vector<TypeOps>& table() {
  static const std::vector<TypeOps> t = [] {
    std::vector<TypeOps> v;
    v.push_back({MessageTraits<msg::Image>::name, MessageTraits<msg::Image>::version, true,
                 []() -> TopicDataType* { return new msg::ImagePubSubType(); }, &write_image, &take_image, {},
                 &kCompactImage, &clear_image_header, &take_image_loaned});
#define TIPFLOW_DDS_VALUE_OPS(Type) \
  if constexpr (!std::is_same_v<msg::Type, msg::Image>) v.push_back(value_ops<msg::Type, msg::Type##PubSubType>(false));
    TIPFLOW_DDS_MESSAGES(TIPFLOW_DDS_VALUE_OPS)
#undef TIPFLOW_DDS_VALUE_OPS
    return v;
  }();
  return t;
}

}  // namespace

// --- images read in place: this reader's own mappings of writers' pools ---

InPlaceReads::Segment::~Segment() {
  if (ours) munmap(const_cast<char*>(ours), size);
}

namespace {

// Maps, read-only, the file mapped at the range of this process's address
// space that holds [p, p + n): Fast DDS's mapping of a writer's pool (a
// file in /dev/shm). Null when the range is not a file's, the file is gone
// (its writer ended before this reader saw it), or mapping fails.
std::shared_ptr<const InPlaceReads::Segment> map_again(const void* p, std::size_t n) {
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    // start-end perms offset dev inode path
    std::istringstream in(line);
    std::string range, perms, dev, path;
    std::uint64_t offset = 0, inode = 0;
    in >> range >> perms >> std::hex >> offset >> dev >> std::dec >> inode >> path;
    const auto dash = range.find('-');
    if (dash == std::string::npos) continue;
    const std::uintptr_t begin = std::stoull(range.substr(0, dash), nullptr, 16);
    const std::uintptr_t end = std::stoull(range.substr(dash + 1), nullptr, 16);
    if (at < begin || at >= end) continue;
    if (at + n > end || path.empty() || path[0] != '/' || inode == 0) return nullptr;
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return nullptr;
    struct stat st {};
    const bool same = fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_ino) == inode;
    void* ours = same ? mmap(nullptr, end - begin, PROT_READ, MAP_SHARED, fd, static_cast<off_t>(offset)) : MAP_FAILED;
    close(fd);  // the mapping keeps the file
    if (ours == MAP_FAILED) return nullptr;
    auto seg = std::make_shared<InPlaceReads::Segment>();
    seg->theirs = reinterpret_cast<const char*>(begin);
    seg->size = end - begin;
    seg->ours = static_cast<const char*>(ours);
    return seg;
  }
  return nullptr;
}

}  // namespace

std::shared_ptr<const InPlaceReads::Segment> InPlaceReads::segment(const eprosima::fastrtps::rtps::GUID_t& writer,
                                                                   const void* p, std::size_t n) {
  const char* c = static_cast<const char*>(p);
  std::lock_guard lk(m_);
  auto& known = by_writer_[writer];
  // Fast DDS maps a writer's pool once; should it map it again elsewhere
  // (the writer unmatched and matched again), its samples fall outside.
  if (known.segment && c >= known.segment->theirs && c + n <= known.segment->theirs + known.segment->size)
    return known.segment;
  // A writer whose samples are in no file (they came by the shared-memory
  // or UDP transport into this reader's own history) is not looked up again
  // for every image.
  if (known.unmappable) return nullptr;
  known.segment = map_again(p, n);
  known.unmappable = !known.segment;
  return known.segment;
}

void InPlaceReads::forget(const eprosima::fastrtps::rtps::GUID_t& writer) {
  std::lock_guard lk(m_);
  by_writer_.erase(writer);
}

const TypeOps* find_type(std::string_view name) {
  for (const auto& t : table())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace tipflow::transport
