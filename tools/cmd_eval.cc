// headtrack eval: score a results CSV against a labelled sequence.
#include <cstdio>

#include "core/evaluation.h"
#include "core/file_util.h"
#include "core/sequence.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/flags.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] = R"(usage: headtrack eval --results RESULTS.csv --truth SEQ_DIR [--json FILE] [--plot FILE.svg]

Reports success at IoU >= 0.5 / 0.6 / 0.7, the area under the success curve, centre error in pixels,
3D error in mm, the false-window rate on frames with no head, and the frames needed to recover after
the head reappears. --plot writes the success curve (the paper's Figures 10/11).)";

int RunEval(const std::vector<std::string>& args) {
  FlagParser flags;
  flags.Value("results").Value("truth").Value("json").Value("plot");
  if (auto s = flags.Parse(args); !s.ok()) return Usage("eval", std::string(s.message()), kUsage);
  if (!flags.Has("results") || !flags.Has("truth")) return Usage("eval", "--results and --truth are required", kUsage);
  if (!flags.positionals().empty()) return Usage("eval", "unexpected argument " + flags.positionals()[0], kUsage);
  auto text = ReadFileToString(flags.Get("results"));
  if (!text.ok()) return Fail("eval", text.status());
  auto results = ParseResultsCsv(*text, flags.Get("results"));
  if (!results.ok()) return Fail("eval", results.status());
  auto truth = SequenceReader::Open(flags.Get("truth"));
  if (!truth.ok()) return Fail("eval", truth.status());
  if (!truth->has_labels()) {
    return Fail("eval", absl::FailedPreconditionError(flags.Get("truth") + " has no labels.csv: nothing to score"));
  }
  std::string name = flags.Get("truth");
  while (name.size() > 1 && name.back() == '/') name.pop_back();
  name = name.substr(name.find_last_of('/') + 1);
  auto scores = ScoreSequence(name, *results, truth->labels(), truth->info().width, truth->info().height);
  if (!scores.ok()) return Fail("eval", scores.status());
  const EvalSummary summary = Summarize({*scores});
  std::printf("%s", SummaryToText(summary).c_str());
  if (flags.Has("json")) {
    if (auto s = WriteFileAtomically(flags.Get("json"), SummaryToJson(summary) + "\n"); !s.ok()) return Fail("eval", s);
  }
  if (flags.Has("plot")) {
    if (auto s = WriteFileAtomically(flags.Get("plot"), SuccessCurvesSvg({*scores}, "success curve: " + name)); !s.ok()) {
      return Fail("eval", s);
    }
  }
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kEvalCommand, "eval", "score results against labels", kUsage, RunEval);

}  // namespace headtrack::tools
