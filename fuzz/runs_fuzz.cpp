// libFuzzer target: a campaign's runs.csv as `uuvmpc campaign merge` reads it back, then written
// and read again: an accepted table must survive the round trip unchanged (the numbers are
// written in their shortest round-trip form). Accepts success and bad-input errors only
// (fuzz_common.hpp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "uuvmpc/io/campaign_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace uuvmpc;
  const std::string path = fuzz::write_scratch("runs.csv", std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::run_guarded("runs", [&] {
    const std::string once = io::campaign_csv(io::read_campaign_csv(path));
    const std::string again_path = fuzz::write_scratch("runs-again.csv", once);
    if (io::campaign_csv(io::read_campaign_csv(again_path)) != once) {
      std::fprintf(stderr, "fuzz runs: runs.csv does not survive a write and a read\n");
      std::abort();
    }
  });
  return 0;
}
