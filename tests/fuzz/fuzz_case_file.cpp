// libFuzzer target of the case-file reader: arbitrary bytes as a case file, read and checked the
// way `odem run` does before it starts (load_case_string, the step count, the time-step check).
// odem::InputError is the expected answer to bad input; any other exception, a crash, a hang or a
// sanitizer report is a bug. tests/run_all.sh runs it for a bounded time on the case files of the
// repository (cases/, tests/data/) with the key dictionary case_file.dict:
//   cmake --preset fuzz && cmake --build --preset fuzz
//   build/fuzz/tests/fuzz/fuzz_case_file -dict=tests/fuzz/case_file.dict -max_total_time=60 \
//       CORPUS_DIR SEED_DIR
// Relative particle files resolve against tests/data/cases (bed.txt, bad_bed.txt are there).
#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "host/scene/case_file.h"
#include "host/common/errors.h"
#include "host/engine/timestep_check.h"

namespace {

// Inputs that are valid but not the parser's business, skipped: [prepare] runs a simulation and
// writes the bed file when it is missing; blocks that make many particles only cost time and
// memory (a generator's count, an agglomerate's grains, the copies of `replicate`).
constexpr double kMaxGeneratedGrains = 10000, kMaxAgglomerateGrains = 200, kMaxCopies = 1000;

// The product of the integers of `key` (a number or an array of numbers) in any [[block]].
bool too_big(const toml::table& root, const char* block, const char* key, double limit) {
  const toml::array* blocks = root[block].as_array();
  if (!blocks) return false;
  for (const toml::node& b : *blocks) {
    const toml::table* t = b.as_table();
    const toml::node* value = t ? t->get(key) : nullptr;
    if (!value) continue;
    double product = 1.0;
    if (const toml::array* a = value->as_array())
      for (const toml::node& e : *a) product *= e.value<double>().value_or(1.0);
    else
      product = value->value<double>().value_or(1.0);
    if (product > limit) return true;
  }
  return false;
}

bool skipped(const std::string& text) {
  toml::table root;
  try {
    root = toml::parse(text);
  } catch (const toml::parse_error&) {
    return false;  // the reader reports it
  }
  return root.contains("prepare") ||
         too_big(root, "random_grains", "count", kMaxGeneratedGrains) ||
         too_big(root, "agglomerate", "grains", kMaxAgglomerateGrains) ||
         too_big(root, "particles", "replicate", kMaxCopies);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (skipped(text)) return -1;  // not added to the corpus
  try {
    const odem::SimulationConfig config =
        odem::load_case_string(text, ODEM_SOURCE_DIR "/tests/data/cases", "fuzz.toml");
    (void)config.total_steps();
    (void)odem::check_time_step(config);
  } catch (const odem::InputError&) {
  }
  return 0;
}
