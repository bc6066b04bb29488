// The compact image form's type support writes msg::Image straight to the
// wire as CompactImage: its bytes must be exactly what the generated
// CompactImage type (and so any DDS tool reading the IDL) writes and reads.
#include <catch2/catch.hpp>
#include <cstring>
#include <memory>

#include "type_table.hpp"

using namespace tipflow;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

std::unique_ptr<msg::Image> image(std::uint32_t width, std::uint32_t height, std::uint32_t channels) {
  auto m = std::make_unique<msg::Image>();  // 3.6 MB: not on the stack
  m->stamp(make_time(123456789012345));
  m->seq(42);
  std::strcpy(m->frame_id().data(), "head_camera");
  m->width(width);
  m->height(height);
  m->encoding(channels == 1 ? msg::ENCODING_MONO8 : msg::ENCODING_BGR8);
  m->step(width * channels);
  for (int j = 0; j < 9; ++j) m->K()[j] = 0.5 * j - 1.0;
  m->data_size(width * height * channels);
  for (std::uint32_t i = 0; i < m->data_size(); ++i) m->data()[i] = static_cast<std::uint8_t>(i * 31 + (i >> 9));
  return m;
}

msg::CompactImage as_compact(const msg::Image& m) {
  msg::CompactImage c;
  c.stamp(m.stamp());
  c.seq(m.seq());
  c.frame_id(m.frame_id());
  c.width(m.width());
  c.height(m.height());
  c.encoding(m.encoding());
  c.step(m.step());
  c.K(m.K());
  c.data().assign(m.data().begin(), m.data().begin() + m.data_size());
  return c;
}

bool same_image(const msg::Image& a, const msg::Image& b) {
  return a.stamp().nanosec() == b.stamp().nanosec() && a.seq() == b.seq() && a.frame_id() == b.frame_id() &&
         a.width() == b.width() && a.height() == b.height() && a.encoding() == b.encoding() && a.step() == b.step() &&
         a.K() == b.K() && a.data_size() == b.data_size() &&
         std::memcmp(a.data().data(), b.data().data(), a.data_size()) == 0;
}

}  // namespace

TEST_CASE("an image in its compact form has the generated CompactImage's wire bytes, both ways") {
  transport::ImageAsCompactType ours;
  msg::CompactImagePubSubType generated;
  // A camera frame, a small grey one, an empty one and one at full capacity.
  const std::uint32_t shapes[][3] = {{640, 480, 3}, {33, 7, 1}, {0, 0, 3}, {1280, 960, 3}};
  for (const auto& s : shapes) {
    INFO(s[0] << "x" << s[1] << "x" << s[2]);
    const auto img = image(s[0], s[1], s[2]);
    msg::CompactImage c = as_compact(*img);

    SerializedPayload_t p_ours(ours.m_typeSize), p_gen(generated.m_typeSize);
    REQUIRE(ours.serialize(img.get(), &p_ours));
    REQUIRE(generated.serialize(&c, &p_gen));
    REQUIRE(p_ours.length == p_gen.length);
    CHECK(std::memcmp(p_ours.data, p_gen.data, p_ours.length) == 0);
    CHECK(p_ours.encapsulation == p_gen.encapsulation);
    // Only the used bytes: the header plus data_size, never Image's capacity.
    CHECK(p_ours.length < 200 + img->data_size());
    CHECK(ours.getSerializedSizeProvider(img.get())() == generated.getSerializedSizeProvider(&c)());

    // What the generated type wrote reads back as the same msg::Image ...
    auto back = std::make_unique<msg::Image>();
    REQUIRE(ours.deserialize(&p_gen, back.get()));
    CHECK(same_image(*img, *back));
    // ... and what ours wrote reads back through the generated type.
    msg::CompactImage c_back;
    REQUIRE(generated.deserialize(&p_ours, &c_back));
    CHECK(c_back == c);
  }
}

TEST_CASE("a compact image claiming more pixels than msg::Image holds is refused, not copied") {
  transport::ImageAsCompactType ours;
  const auto img = image(16, 16, 1);
  SerializedPayload_t p(ours.m_typeSize);
  REQUIRE(ours.serialize(img.get(), &p));
  // The sequence length sits just before the 256 pixel bytes at the end.
  const std::uint32_t too_many = 3686401;
  std::memcpy(p.data + p.length - 256 - 4, &too_many, 4);
  auto back = std::make_unique<msg::Image>();
  CHECK_FALSE(ours.deserialize(&p, back.get()));
  // A corrupt data_size is not sent either.
  img->data_size(3686401);
  CHECK_FALSE(ours.serialize(img.get(), &p));
}
