// remove_dead_segments: only segments whose owner's lock is free go.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "tipflow/transport/supervisor.hpp"

namespace fs = std::filesystem;

namespace {

void touch(const fs::path& p, std::size_t bytes) {
  std::ofstream f(p, std::ios::binary);
  f << std::string(bytes, '\0');
}

}  // namespace

TEST_CASE("dead Fast DDS segments are removed, live ones (their lock held) and other files are not") {
  const fs::path dir = fs::temp_directory_path() / ("tipflow_shm_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string dead = "fastrtps_0123456789abcdef", live = "fastrtps_fedcba9876543210";
  touch(dir / dead, 3 << 20);
  touch(dir / (dead + "_el"), 0);
  touch(dir / live, 1 << 20);
  touch(dir / (live + "_el"), 0);
  // Not segments: a port and its lock, a data-sharing pool, a short name.
  for (const std::string n : {"fastrtps_port7411", "fastrtps_port7411_el", "fast_datasharing_01.0f.aa_el",
                              "fastrtps_0123_el"})
    touch(dir / n, 16);
  // The live owner: an exclusive flock on its _el, as Fast DDS holds it.
  const int fd = open((dir / (live + "_el")).c_str(), O_RDONLY);
  REQUIRE(fd >= 0);
  REQUIRE(flock(fd, LOCK_EX | LOCK_NB) == 0);

  const auto c = tipflow::transport::remove_dead_segments(dir.string());
  CHECK(c.segments == 1);
  CHECK(c.bytes == (3u << 20));
  CHECK(c.in_use == 1);
  CHECK_FALSE(fs::exists(dir / dead));
  CHECK_FALSE(fs::exists(dir / (dead + "_el")));
  CHECK(fs::exists(dir / live));
  CHECK(fs::exists(dir / (live + "_el")));
  for (const std::string n : {"fastrtps_port7411", "fastrtps_port7411_el", "fast_datasharing_01.0f.aa_el",
                              "fastrtps_0123_el"})
    CHECK(fs::exists(dir / n));

  // Once its owner is gone, the live one goes too; a missing directory is no error.
  close(fd);
  const auto again = tipflow::transport::remove_dead_segments(dir.string());
  CHECK(again.segments == 1);
  CHECK(again.in_use == 0);
  CHECK_FALSE(fs::exists(dir / live));
  fs::remove_all(dir);
  CHECK(tipflow::transport::remove_dead_segments(dir.string()).segments == 0);
}
