// libFuzzer target: the score and step tables `mine`, `compare`, `report` and
// `finetune` read (`hindsight.scores/1`, `hindsight.steps/1`, CSV and JSON).
// The first byte picks the reader, the rest is the text. Oracles
// (fuzz_oracle.h): refusals are one-line library errors; an accepted table
// can be written again, and write -> read -> write is byte-identical.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "driving/io/score_files.h"
#include "fuzz/fuzz_oracle.h"

namespace {

using namespace hindsight;

template <typename Parse, typename Write>
void Check(std::string_view text, Parse parse, Write write) {
  std::string once;
  if (!fuzz::Accepts([&] { once = write(parse(text, "fuzz.table")); })) {
    // Refused on reading is fine; refused on writing what was read is not,
    // unless reading refused: tell them apart.
    bool read = false;
    fuzz::Accepts([&] {
      parse(text, "fuzz.table");
      read = true;
    });
    if (read)
      fuzz::Finding("an accepted table cannot be written", std::string(text.substr(0, 300)));
    return;
  }
  try {
    fuzz::ExpectSame(write(parse(once, "again.table")), once, "write -> read -> write");
  } catch (const std::exception& e) {
    fuzz::Finding("a written table does not read back", e.what());
  }
}

// A step table's reader and writer also carry the parameters.
template <typename Parse, typename Write>
void CheckSteps(std::string_view text, Parse parse, Write write) {
  ScoreParams params;
  Check(
      text,
      [&](std::string_view s, const std::string& source) { return parse(s, source, &params); },
      [&](const StepTable& t) { return write(t, params); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = fuzz::Text(data + 1, size - 1);
  switch (data[0] % 4) {
    case 0:
      Check(text, ParseScoreTableCsv, [](const ScoreTable& t) { return ScoreTableToCsv(t); });
      break;
    case 1:
      Check(text, ParseScoreTableJson, [](const ScoreTable& t) { return ScoreTableToJson(t); });
      break;
    case 2:
      CheckSteps(text, ParseStepTableCsv, StepTableToCsv);
      break;
    default:
      CheckSteps(text, ParseStepTableJson, StepTableToJson);
      break;
  }
  return 0;
}
