// headtrack experiment: the paper's protocol end to end. Simulate; train on the movies of six
// subjects; test on held-out movies of those six ("seen") and on the two subjects never trained on
// ("unseen"); evaluate the full method and its ablations; write a report.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/evaluation.h"
#include "core/file_util.h"
#include "core/sim/simulator.h"
#include "core/sim/presets.h"
#include "core/track_sequence.h"
#include "core/trainer.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "tools/flags.h"
#include "tools/progress.h"
#include "tools/track_montage.h"

namespace headtrack::tools {
namespace {

constexpr char kUsage[] = R"(usage: headtrack experiment [--preset paper|quick] --out DIR [flags]

Runs the paper's protocol end to end and writes DIR/report.md, DIR/metrics.json, success-curve
plots (SVG) and tracked-frame montages (PNG).

flags:
  --preset P        paper (default): 10 movies of 8 subjects for training and unseen tests, plus a
                    held-out movie of each of the 6 training subjects; quick: a small version
  --seed N          simulation seed (default 1)
  --head-scan FILE  OBJ head for the unseen-geometry test (default: the shared head scan when present)
  --candidates N    representatives the full method and its variants correlate and interpolate
                    (1..256, default 96; the nearest-only ablation keeps its one)
  --threads N       worker threads (default: all cores))";

struct Variant {
  std::string name;
  TrackerOptions options;
};

struct GroupResult {
  std::vector<SequenceScores> scores;
  EvalSummary summary;
};

absl::StatusOr<GroupResult> Evaluate(const std::shared_ptr<const Model>& model,
                                     const std::vector<const LabelledSequence*>& seqs, const TrackerOptions& options) {
  GroupResult g;
  for (const LabelledSequence* s : seqs) {
    auto results = TrackSequence(model, *s, options);
    if (!results.ok()) return results.status();
    auto sc = ScoreSequence(s->name, *results, s->labels, s->info.width, s->info.height);
    if (!sc.ok()) return sc.status();
    g.scores.push_back(std::move(*sc));
  }
  g.summary = Summarize(g.scores);
  return g;
}

std::string Pct(double f) { return absl::StrFormat("%.1f %%", 100 * f); }

absl::StatusOr<std::vector<sim::SimulatedSequence>> SimulateAll(const std::vector<sim::SequenceSpec>& specs,
                                                                int threads, const std::string& label) {
  std::vector<sim::SimulatedSequence> out;
  Progress progress(label);
  for (size_t i = 0; i < specs.size(); ++i) {
    auto s = sim::Simulate(specs[i], threads);
    if (!s.ok()) return s.status();
    out.push_back(std::move(*s));
    progress.Update(static_cast<int64_t>(i + 1), static_cast<int64_t>(specs.size()), specs[i].name);
  }
  progress.Finish();
  return out;
}

absl::Status WriteMontage(const std::shared_ptr<const Model>& model, const LabelledSequence& seq,
                          const TrackerOptions& options, const std::string& path) {
  MontageOptions mo;
  mo.frames = 18;
  mo.scale = 3;
  auto picture = TrackMontage(model, seq, options, mo);
  if (!picture.ok()) return picture.status();
  return WritePngRgb(path, *picture);
}

int RunExperiment(const std::vector<std::string>& args) {
  const auto t0 = std::chrono::steady_clock::now();
  FlagParser flags;
  flags.Value("preset").Value("out").Value("seed").Value("head-scan").Value("threads").Value("candidates");
  if (auto s = flags.Parse(args); !s.ok()) return Usage("experiment", std::string(s.message()), kUsage);
  if (!flags.Has("out")) return Usage("experiment", "--out DIR is required", kUsage);
  const std::string preset = flags.Get("preset", "paper");
  if (preset != "paper" && preset != "quick") return Usage("experiment", "--preset must be paper or quick", kUsage);
  auto seed = flags.GetInt("seed", 1);
  auto threads_flag = flags.GetInt("threads", 0);
  auto candidates = flags.GetInt("candidates", TrackerOptions{}.max_candidates);
  if (!seed.ok() || !threads_flag.ok() || !candidates.ok()) {
    return Usage("experiment", "--seed, --threads and --candidates take integers", kUsage);
  }
  // Every variant and test tracks with these options, apart from what a variant changes.
  TrackerOptions base;
  base.max_candidates = *candidates;
  if (!base.Validate().ok()) {
    return Usage("experiment", absl::StrCat("--candidates must be in 1..256, got ", *candidates), kUsage);
  }
  if (*threads_flag < 0 || *threads_flag > kMaxTrainingThreads) {
    return Usage("experiment", absl::StrCat("--threads must be in 0..", kMaxTrainingThreads, " (0: every core), got ", *threads_flag), kUsage);
  }
  const int threads = *threads_flag > 0 ? *threads_flag : std::max(1u, std::thread::hardware_concurrency());
  const std::string out = flags.Get("out");
  if (auto s = MakeDirs(out); !s.ok()) return Fail("experiment", s);

  // 1. Data. The training/unseen movies and the held-out "seen" movies.
  auto train_specs = sim::PresetSpecs(preset == "paper" ? "paper" : "quick", static_cast<uint64_t>(*seed));
  if (!train_specs.ok()) return Fail("experiment", train_specs.status());
  std::vector<sim::SequenceSpec> seen_specs;
  if (preset == "paper") {
    auto s = sim::PresetSpecs("paper-test", static_cast<uint64_t>(*seed));
    if (!s.ok()) return Fail("experiment", s.status());
    seen_specs = *s;
  }
  auto all = SimulateAll(*train_specs, threads, "simulate");
  if (!all.ok()) return Fail("experiment", all.status());
  auto seen_sim = SimulateAll(seen_specs, threads, "simulate held-out");
  if (!seen_sim.ok()) return Fail("experiment", seen_sim.status());

  // Unseen subjects: the last two subjects of the preset.
  std::vector<std::string> subjects;
  for (const auto& s : *train_specs) {
    if (std::find(subjects.begin(), subjects.end(), s.subject) == subjects.end()) subjects.push_back(s.subject);
  }
  std::sort(subjects.begin(), subjects.end());
  const size_t n_unseen = subjects.size() >= 4 ? 2 : 1;
  const std::vector<std::string> unseen_subjects(subjects.end() - n_unseen, subjects.end());
  auto is_unseen = [&](const std::string& s) {
    return std::find(unseen_subjects.begin(), unseen_subjects.end(), s) != unseen_subjects.end();
  };
  std::vector<const LabelledSequence*> train, seen, unseen;
  for (const auto& s : *all) (is_unseen(s.seq.info.subject) ? unseen : train).push_back(&s.seq);
  for (const auto& s : *seen_sim) seen.push_back(&s.seq);
  // The quick preset has no held-out movies of the training subjects: its report says "seen: not
  // measured" rather than testing on training frames.

  // 2. Train.
  TrainerOptions topt;
  topt.threads = threads;
  Progress tp("train");
  auto model = TrainModel(train, topt, [&](int64_t d, int64_t t, const std::string& st) { tp.Update(d, t, st); });
  tp.Finish();
  if (!model.ok()) return Fail("experiment", model.status());
  if (auto s = (*model)->Save(out + "/model.htm"); !s.ok()) return Fail("experiment", s);
  int train_frames = 0;
  for (auto* s : train) train_frames += static_cast<int>(s->frames.size());

  // 3. Evaluate the method and its ablations.
  std::vector<Variant> variants(4, Variant{"", base});
  variants[0].name = "nearest representative only";
  variants[0].options.mode = InterpolationMode::kNearestOnly;
  variants[1].name = "interpolation without correlation";
  variants[1].options.mode = InterpolationMode::kWithoutCorrelation;
  variants[2].name = "full method";
  variants[3].name = "full method + smoothing";
  variants[3].options.smoothing = true;
  std::map<std::string, GroupResult> seen_r, unseen_r;
  for (const Variant& v : variants) {
    if (!seen.empty()) {
      auto g = Evaluate(*model, seen, v.options);
      if (!g.ok()) return Fail("experiment", g.status());
      seen_r[v.name] = std::move(*g);
    }
    auto g = Evaluate(*model, unseen, v.options);
    if (!g.ok()) return Fail("experiment", g.status());
    unseen_r[v.name] = std::move(*g);
  }

  // 4. Unseen geometry: a scanned head, tracked by the model trained on procedural heads only.
  std::string scan = flags.Get("head-scan");
  if (scan.empty()) {
    for (const char* c : {"../shared/data/head-scan/lee-perry-smith-bust.obj", "../../shared/data/head-scan/lee-perry-smith-bust.obj"}) {
      if (std::filesystem::exists(c)) {
        scan = c;
        break;
      }
    }
  }
  std::optional<GroupResult> scan_r;
  std::string scan_note;
  if (!scan.empty()) {
    std::vector<sim::SequenceSpec> specs;
    for (const auto& s : *train_specs) {
      if (!is_unseen(s.subject)) continue;
      sim::SequenceSpec sp = s;
      sp.head_mesh_path = scan;
      sp.name = "scan_" + s.name;
      specs.push_back(sp);
    }
    auto scan_sim = SimulateAll(specs, threads, "simulate scanned head");
    if (!scan_sim.ok()) return Fail("experiment", scan_sim.status());
    std::vector<const LabelledSequence*> ptrs;
    for (const auto& s : *scan_sim) ptrs.push_back(&s.seq);
    auto g = Evaluate(*model, ptrs, base);
    if (!g.ok()) return Fail("experiment", g.status());
    scan_r = std::move(*g);
    (void)WriteMontage(*model, (*scan_sim)[0].seq, base, out + "/montage_scan.png");
  } else {
    scan_note = "not run: no head scan found (pass --head-scan FILE.obj)";
  }

  // 5. Pictures and report.
  const GroupResult& full_unseen = unseen_r["full method"];
  (void)WriteFileAtomically(out + "/success_unseen.svg",
                            SuccessCurvesSvg(full_unseen.scores, "unseen subjects (cf. the paper's Figure 11)"));
  if (!seen.empty()) {
    (void)WriteFileAtomically(out + "/success_seen.svg",
                              SuccessCurvesSvg(seen_r["full method"].scores, "seen subjects (cf. the paper's Figure 10)"));
    (void)WriteMontage(*model, *seen[0], base, out + "/montage_seen.png");
  }
  (void)WriteMontage(*model, *unseen[0], base, out + "/montage_unseen.png");

  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const TrainingSummary& ts = (*model)->summary();
  std::string md = absl::StrFormat(
      "# headtrack experiment: preset %s, seed %d\n\n"
      "Training: %d movies of subjects other than %s, %d frames -> %lld representatives (%lld no-head) at %lld "
      "location buckets in %.2f s.\n"
      "Seen test: %d held-out movies of the training subjects. Unseen test: %d movies of %s.\n"
      "Tracking correlates and interpolates the %d representatives nearest by D.\n"
      "Success counts frames with a visible head; IoU (intersection over union) is the overlap.\n\n",
      preset, *seed, static_cast<int>(train.size()), absl::StrJoin(unseen_subjects, ", "), train_frames,
      static_cast<long long>(ts.representatives), static_cast<long long>(ts.negative_representatives),
      static_cast<long long>(ts.location_buckets), ts.train_seconds, static_cast<int>(seen.size()),
      static_cast<int>(unseen.size()), absl::StrJoin(unseen_subjects, ", "), base.max_candidates);
  md += "## Against the paper\n\n| test subjects | IoU >= 0.7 | IoU >= 0.6 | IoU >= 0.5 | paper, >= 70 % overlap | paper, >= 60 % overlap |\n|---|---|---|---|---|---|\n";
  std::string table;
  if (!seen.empty()) {
    const EvalSummary& s = seen_r["full method"].summary;
    table += absl::StrFormat("| seen (in training set) | %s | %s | %s | 85 %% | 95 %% |\n", Pct(s.success_70), Pct(s.success_60),
                             Pct(s.success_50));
  } else {
    table += "| seen (in training set) | not measured (quick preset has no held-out movies) | | | 85 % | 95 % |\n";
  }
  {
    const EvalSummary& s = full_unseen.summary;
    table += absl::StrFormat("| unseen (not in training set) | %s | %s | %s | 80 %% | 90 %% |\n", Pct(s.success_70),
                             Pct(s.success_60), Pct(s.success_50));
  }
  md += table;
  md += "\n## Ablations\n\n| variant | seen IoU >= 0.7 | seen IoU >= 0.5 | unseen IoU >= 0.7 | unseen IoU >= 0.5 | unseen AUC |\n|---|---|---|---|---|---|\n";
  std::string ablation;
  for (const Variant& v : variants) {
    const EvalSummary& u = unseen_r[v.name].summary;
    std::string s70 = "-", s50 = "-";
    if (!seen.empty()) {
      s70 = Pct(seen_r[v.name].summary.success_70);
      s50 = Pct(seen_r[v.name].summary.success_50);
    }
    ablation += absl::StrFormat("| %s | %s | %s | %s | %s | %.3f |\n", v.name, s70, s50, Pct(u.success_70),
                                Pct(u.success_50), u.auc);
  }
  md += ablation;
  auto details = [&](const std::string& title, const EvalSummary& s) {
    return absl::StrFormat("\n### %s (full method)\n\n```\n%s```\n", title, SummaryToText(s));
  };
  if (!seen.empty()) md += details("Seen subjects", seen_r["full method"].summary);
  md += details("Unseen subjects", full_unseen.summary);
  md += "\n## Unseen geometry: a real head scan\n\n";
  if (scan_r) {
    md += absl::StrFormat(
        "Movies of the unseen subjects' bodies and motion with the scanned head (Lee Perry-Smith, "
        "Infinite-Realities, CC BY 3.0) instead of the procedural one, tracked by the model trained on procedural "
        "heads only: success at IoU >= 0.7 on %s of frames, at IoU >= 0.5 on %s.\n",
        Pct(scan_r->summary.success_70), Pct(scan_r->summary.success_50));
    md += details("Scanned head", scan_r->summary);
  } else {
    md += scan_note + "\n";
  }
  md += absl::StrFormat(
      "\n## Pictures\n\n- `success_seen.svg`, `success_unseen.svg`: one success curve per test movie.\n"
      "- `montage_*.png`: tracked frames; green = label, cyan = candidates, red = interpolated window.\n\n"
      "Total run time %.1f s.\n",
      total_s);
  if (auto s = WriteFileAtomically(out + "/report.md", md); !s.ok()) return Fail("experiment", s);

  std::string json = "{\n";
  absl::StrAppendFormat(&json,
                        "  \"preset\": \"%s\", \"seed\": %d, \"train_frames\": %d, \"representatives\": %lld, "
                        "\"candidates\": %d,\n",
                        preset, *seed, train_frames, static_cast<long long>(ts.representatives), base.max_candidates);
  for (const Variant& v : variants) {
    std::string key = v.name;
    std::replace(key.begin(), key.end(), ' ', '_');
    std::replace(key.begin(), key.end(), '+', 'p');
    if (!seen.empty()) absl::StrAppendFormat(&json, "  \"seen/%s\": %s,\n", key, SummaryToJson(seen_r[v.name].summary));
    absl::StrAppendFormat(&json, "  \"unseen/%s\": %s,\n", key, SummaryToJson(unseen_r[v.name].summary));
  }
  if (scan_r) absl::StrAppendFormat(&json, "  \"scan_head/full_method\": %s,\n", SummaryToJson(scan_r->summary));
  absl::StrAppendFormat(&json, "  \"total_seconds\": %.2f\n}\n", total_s);
  if (auto s = WriteFileAtomically(out + "/metrics.json", json); !s.ok()) return Fail("experiment", s);

  std::printf("\n| test subjects | IoU >= 0.7 | IoU >= 0.6 | IoU >= 0.5 | paper, >= 70 %% | paper, >= 60 %% |\n%s\n"
              "| variant | seen >= 0.7 | seen >= 0.5 | unseen >= 0.7 | unseen >= 0.5 | unseen AUC |\n%s\n",
              table.c_str(), ablation.c_str());
  if (!seen.empty()) std::printf("seen, full method:\n%s\n", SummaryToText(seen_r["full method"].summary).c_str());
  std::printf("unseen, full method:\n%s\n", SummaryToText(full_unseen.summary).c_str());
  if (scan_r) std::printf("scanned head (unseen geometry):\n%s\n", SummaryToText(scan_r->summary).c_str());
  std::printf("report: %s/report.md (%.1f s)\n", out.c_str(), total_s);
  return 0;
}

}  // namespace

HT_REGISTER_COMMAND(kExperimentCommand, "experiment", "run the paper's protocol end to end and report", kUsage,
                    RunExperiment);

}  // namespace headtrack::tools
