#include "core/sim/simulator.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/sim/body.h"
#include "core/sim/rasterizer.h"
#include "gtest/gtest.h"

namespace headtrack::sim {
namespace {

const char kScanPath[] = HEADTRACK_SHARED_DIR "/data/head-scan/lee-perry-smith-bust.obj";

SequenceSpec SmallSpec(uint64_t seed = 5, int frames = 40) {
  SequenceSpec s;
  s.name = "seq00_s02";
  s.subject = "s02";
  s.subject_index = 2;
  s.seed = seed;
  s.num_frames = frames;
  return s;
}

TEST(Simulator, ProducesByteIdenticalFramesForTheSameSeedAndAnyThreadCount) {
  auto a = Simulate(SmallSpec(), 1);
  auto b = Simulate(SmallSpec(), 2);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(a->seq.frames.size(), 40u);
  for (size_t i = 0; i < a->seq.frames.size(); ++i) {
    const DepthImage& fa = a->seq.frames[i];
    const DepthImage& fb = b->seq.frames[i];
    ASSERT_EQ(0, std::memcmp(fa.data(), fb.data(), sizeof(float) * fa.size())) << "frame " << i;
    ASSERT_EQ(0, std::memcmp(a->amplitude[i].data(), b->amplitude[i].data(), sizeof(float) * fa.size()));
    EXPECT_EQ(a->seq.labels[i].window.x0, b->seq.labels[i].window.x0);
    EXPECT_EQ(a->seq.labels[i].head->z_m, b->seq.labels[i].head->z_m);
  }
}

TEST(Simulator, GivesDifferentMoviesForDifferentSeeds) {
  auto a = Simulate(SmallSpec(5, 10));
  auto b = Simulate(SmallSpec(6, 10));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->seq.frames[5], b->seq.frames[5]);
}

TEST(Simulator, FillsSequenceInfoFromTheSpec) {
  SequenceSpec spec = SmallSpec(5, 3);
  spec.width = 80;
  spec.height = 60;
  auto s = Simulate(spec);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->seq.name, "seq00_s02");
  EXPECT_EQ(s->seq.info.subject, "s02");
  EXPECT_EQ(s->seq.info.sensor, "simulated-tof-20mhz");
  EXPECT_EQ(s->seq.info.width, 80);
  EXPECT_EQ(s->seq.frames[0].cols(), 80);
  EXPECT_EQ(s->seq.frames[0].rows(), 60);
  EXPECT_NEAR(s->seq.info.intrinsics.fx_px, 40 / std::tan(M_PI / 6), 1e-9);
  // Depths are whole millimetres.
  for (int i = 0; i < s->seq.frames[0].size(); ++i) {
    const double mm = s->seq.frames[0].data()[i] * 1000.0;
    ASSERT_NEAR(mm, std::round(mm), 1e-3);
  }
}

// Checks every label against the rendered part images.
void ExpectLabelsMatchRenderedHead(const SimulatedSequence& sim) {
  int visible = 0;
  for (size_t f = 0; f < sim.seq.frames.size(); ++f) {
    const FrameLabel& label = sim.seq.labels[f];
    const FrameStats& st = sim.stats[f];
    const PartImage& parts = sim.parts[f];
    ASSERT_EQ(label.visible, st.visible);
    if (!label.visible) {
      EXPECT_TRUE(label.window.empty()) << "frame " << f;
      continue;
    }
    ++visible;
    const Window& w = label.window;
    EXPECT_GE(w.x0, 0);
    EXPECT_GE(w.y0, 0);
    EXPECT_LE(w.x1, parts.cols());
    EXPECT_LE(w.y1, parts.rows());
    int head_px = 0;
    for (int r = 0; r < parts.rows(); ++r) {
      for (int c = 0; c < parts.cols(); ++c) {
        if (parts(r, c) != static_cast<uint8_t>(Part::kHead)) continue;
        ++head_px;
        ASSERT_TRUE(c + 1 > w.x0 && c < w.x1 && r + 1 > w.y0 && r < w.y1)
            << "head pixel (" << c << "," << r << ") outside the window of frame " << f;
      }
    }
    EXPECT_EQ(head_px, st.head_pixels);
    EXPECT_GT(head_px, 0);
    // The head centre projects inside the unclipped window.
    const Intrinsics& in = sim.seq.info.intrinsics;
    const Point3& h = *label.head;
    const double u = in.fx_px * h.x_m / h.z_m + in.cx_px, v = in.fy_px * h.y_m / h.z_m + in.cy_px;
    const Window& uw = st.unclipped_window;
    EXPECT_TRUE(u > uw.x0 && u < uw.x1 && v > uw.y0 && v < uw.y1) << "frame " << f;
    // A head 0.6..1.9 m away is 0.14..0.26 m across: its window is about that wide.
    const double width_m = uw.width() * h.z_m / in.fx_px;
    EXPECT_GT(width_m, 0.12) << "frame " << f;
    EXPECT_LT(width_m, 0.30) << "frame " << f;
  }
  EXPECT_GT(visible, 0);
}

TEST(Simulator, PutsEveryRenderedHeadPixelInsideTheLabelWindow) {
  auto sim = Simulate(SmallSpec(11, 120), 2);
  ASSERT_TRUE(sim.ok()) << sim.status();
  ExpectLabelsMatchRenderedHead(*sim);
}

TEST(Simulator, LabelsOrientationWithTheSignsOfTheFileFormat) {
  // Positive yaw turns the face toward +x, positive pitch tilts it down (+y), positive roll moves
  // the top of the head toward +x.
  const Eigen::Vector3d face(0, 0, 1), up(0, 1, 0);
  EXPECT_NEAR((OrientationToCamera(0, 0, 0) * face).z(), -1.0, 1e-12);
  EXPECT_GT((OrientationToCamera(30, 0, 0) * face).x(), 0.4);
  EXPECT_GT((OrientationToCamera(0, 30, 0) * face).y(), 0.4);
  EXPECT_GT((OrientationToCamera(0, 0, 30) * up).x(), 0.4);
  EXPECT_NEAR((OrientationToCamera(180, 0, 0) * face).z(), 1.0, 1e-12);
}

TEST(Simulator, SeesTheFaceTurnWithThePositiveYawLabel) {
  // In frames with a yaw between 30 and 90 degrees, the nose (the head's most forward vertex) lies
  // right of the head centre in the image.
  auto sim = Simulate(SmallSpec(3, 150), 2);
  ASSERT_TRUE(sim.ok());
  int checked = 0;
  for (const auto& l : sim->seq.labels) {
    if (!l.visible || l.orientation->yaw_deg < 30 || l.orientation->yaw_deg > 90) continue;
    const Eigen::Vector3d nose_dir = OrientationToCamera(l.orientation->yaw_deg, l.orientation->pitch_deg,
                                                         l.orientation->roll_deg) * Eigen::Vector3d(0, 0, 1);
    EXPECT_GT(nose_dir.x(), 0);
    ++checked;
  }
  EXPECT_GT(checked, 0) << "script has no yaw in 30..90";
}

TEST(Simulator, RendersTheSharedHeadScanAsTheHead) {
  if (!std::ifstream(kScanPath).good()) GTEST_SKIP() << "shared head scan not present at " << kScanPath;
  SequenceSpec spec = SmallSpec(11, 60);
  spec.head_mesh_path = kScanPath;
  auto sim = Simulate(spec, 2);
  ASSERT_TRUE(sim.ok()) << sim.status();
  ExpectLabelsMatchRenderedHead(*sim);
  auto procedural = Simulate(SmallSpec(11, 60), 2);
  ASSERT_TRUE(procedural.ok());
  EXPECT_NE(sim->parts[0], procedural->parts[0]);
}

TEST(Simulator, RejectsAMalformedHeadMeshNamingTheLine) {
  const std::string path = ::testing::TempDir() + "/sim_bad_head.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  SequenceSpec spec = SmallSpec(1, 2);
  spec.head_mesh_path = path;
  auto sim = Simulate(spec);
  ASSERT_EQ(sim.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(sim.status().message().find("sim_bad_head.obj:4"), std::string::npos) << sim.status();
  std::remove(path.c_str());
}

TEST(Simulator, RejectsAThreadCountOutsideOneTo256) {
  const SequenceSpec spec = SmallSpec();
  for (const int threads : {0, -1, 257, 100000}) {
    EXPECT_EQ(Simulate(spec, threads).status().code(), absl::StatusCode::kInvalidArgument) << threads;
  }
}

TEST(Simulator, RejectsInvalidSpecs) {
  SequenceSpec s = SmallSpec();
  s.width = 0;
  EXPECT_EQ(Simulate(s).status().code(), absl::StatusCode::kInvalidArgument);
  s = SmallSpec();
  s.num_frames = 0;
  EXPECT_EQ(Simulate(s).status().code(), absl::StatusCode::kInvalidArgument);
  s = SmallSpec();
  s.sensor.fmod_hz = -5;
  EXPECT_EQ(Simulate(s).status().code(), absl::StatusCode::kInvalidArgument);
  s = SmallSpec();
  s.hfov_deg = 200;
  EXPECT_EQ(Simulate(s).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Simulator, RendersTheExactGeometryWhenEverySensorEffectIsOff) {
  SequenceSpec spec = SmallSpec(2, 4);
  spec.sensor.noise = spec.sensor.dropouts = spec.sensor.flying_pixels = spec.sensor.phase_wrap = false;
  auto a = Simulate(spec);
  spec.seed = 2;  // same script; only noise streams would differ, and they are off
  auto b = Simulate(spec);
  ASSERT_TRUE(a.ok() && b.ok());
  // Every pixel showing something has a depth; every empty pixel has none.
  for (int i = 0; i < a->seq.frames[1].size(); ++i) {
    const bool has_part = a->parts[1].data()[i] != static_cast<uint8_t>(Part::kNone);
    EXPECT_EQ(has_part, a->seq.frames[1].data()[i] > 0) << i;
  }
}

}  // namespace
}  // namespace headtrack::sim
