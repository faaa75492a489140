// Motion-capture exports as the lab's software writes them (Vicon Nexus trajectories, OptiTrack
// Motive, Qualisys TSV): read, the camera's dropouts repaired and counted against the clean track
// (the oracle), long gaps never filled, bad layouts refused naming the line.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cdpr/host/estimation/marker_repair.hpp"
#include "cdpr/host/estimation/mocap_export.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"
#include "cdpr/host/estimation/record_import.hpp"

namespace cdpr::host {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Four markers on a rigid plate swinging in two damped modes (1.6 and 1.97 Hz, 20 mm and 0.1 rad),
// 10 s at 100 Hz: the truth the repairs are checked against.
MarkerTrack swinging_plate(double seconds = 10.0) {
  MarkerTrack t;
  t.format = "nexus";
  t.rate = 100.0;
  t.markers = {"platform:points1", "platform:points2", "platform:points3", "platform:points4"};
  const Eigen::Vector3d local[4] = {
      {0.075, -0.075, 0.27}, {0.075, 0.075, 0.27}, {-0.075, 0.075, 0.27}, {-0.075, -0.075, 0.05}};
  const int n = static_cast<int>(seconds * t.rate) + 1;
  t.t.resize(n);
  t.xyz.resize(n, 12);
  for (int k = 0; k < n; ++k) {
    const double s = k / t.rate;
    t.t[k] = s;
    const double x = 0.02 * std::exp(-0.05 * s) * std::cos(2 * M_PI * 1.6 * s);
    const double roll = 0.1 * std::exp(-0.04 * s) * std::sin(2 * M_PI * 1.97 * s + 0.3);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (int m = 0; m < 4; ++m)
      t.xyz.block<1, 3>(k, 3 * m) = (Eigen::Vector3d(x, 0.01, -0.119) + R * local[m]).transpose();
  }
  return t;
}

TEST(MocapExport, NexusTrajectoriesAsExportedAreRead) {
  // The layout exactly: section name, rate, names over three columns, axes, units, frames; an empty
  // cell where a marker was not seen; a Devices section before it is skipped.
  for (const char d : {',', '\t'}) {
    std::string text = "Devices\n1000\n\nTrajectories\n100\n";
    auto row = [d](std::initializer_list<const char*> cells) {
      std::string s;
      bool first = true;
      for (const char* c : cells) {
        if (!first) s += d;
        s += c;
        first = false;
      }
      return s + "\n";
    };
    text += row({"", "", "platform:points1", "", "", "platform:points2", "", ""});
    text += row({"Frame", "Sub Frame", "X", "Y", "Z", "X", "Y", "Z"});
    text += row({"", "", "mm", "mm", "mm", "mm", "mm", "mm"});
    text += row({"1", "0", "10.5", "-20", "1500", "100", "200", "1400.25"});
    text += row({"2", "0", "", "", "", "101", "201", "1401"});
    text += row({"3", "0", "11", "-21", "1501", "102", "202", "1402"});
    EXPECT_EQ(detect_export_format(text), "nexus");
    const Result<MarkerTrack> t = parse_mocap_export(text);
    ASSERT_TRUE(t) << t.error().message;
    ASSERT_EQ(t->markers.size(), 2u);
    EXPECT_EQ(t->markers[0], "platform:points1");
    EXPECT_EQ(t->rate, 100.0);
    ASSERT_EQ(t->frames(), 3);
    EXPECT_NEAR(t->t[2], 0.02, 1e-15);
    EXPECT_NEAR(t->xyz(0, 0), 0.0105, 1e-15);  // mm → m
    EXPECT_NEAR(t->xyz(0, 5), 1.40025, 1e-15);
    EXPECT_FALSE(t->seen(1, 0));
    EXPECT_TRUE(t->seen(1, 1));
  }
}

TEST(MocapExport, NexusRoundTripWithGapsAndSwapsIsRepairedAndCounted) {
  const MarkerTrack truth = swinging_plate();
  MarkerTrack dirty = truth;
  DropoutSettings d;
  d.gaps = 12;
  d.max_gap_frames = 8;
  d.swaps = 3;
  d.seed = 5;
  add_dropouts(dirty, d);
  int unseen = 0;
  for (int k = 0; k < dirty.frames(); ++k)
    for (int m = 0; m < 4; ++m) unseen += dirty.seen(k, m) ? 0 : 1;
  ASSERT_GT(unseen, 12);
  for (const char delimiter : {',', '\t'}) {
    const std::string text = format_nexus_trajectories(dirty, delimiter);
    const Result<ImportedRecord> in = import_record(text, "test.csv");
    ASSERT_TRUE(in) << in.error().message;
    EXPECT_EQ(in->format, "nexus");
    const MarkerRepairReport& r = in->repair;
    EXPECT_EQ(r.swaps, 3);
    int filled = 0, counted = 0;
    for (const MarkerRepairReport::Marker& m : r.markers) {
      EXPECT_FALSE(m.dropped) << m.name << ": " << m.why;
      filled += m.frames_filled;
      counted += m.unseen;
      EXPECT_LE(m.longest_gap, 2 * d.max_gap_frames);  // two gaps may touch
    }
    EXPECT_EQ(counted, unseen);
    EXPECT_EQ(filled, unseen);
    ASSERT_EQ(in->record.samples(), truth.frames());
    ASSERT_EQ(in->record.channels(), 12);
    // Against the clean track: the cubic across ≤ 16 frames of a 2 Hz swing within 0.1 mm; every
    // swapped frame back where it belongs (the file's 1 nm rounding aside).
    const double worst = (in->record.y - truth.xyz).cwiseAbs().maxCoeff();
    EXPECT_LT(worst, 1e-4) << worst;
  }
}

TEST(MocapExport, LongGapsAreNeverFilled) {
  const MarkerTrack truth = swinging_plate();
  MarkerTrack t = truth;
  // Marker 3 lost for 0.5 s (50 frames) in the middle.
  for (int k = 400; k < 450; ++k) t.xyz.block<1, 3>(k, 6).setConstant(kNaN);
  MarkerRepairOptions o;
  o.max_gap = 0.1;
  Result<RepairedRecord> r = repair_markers(t, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->report.markers[2].dropped);
  EXPECT_EQ(r->report.markers[2].longest_gap, 50);
  EXPECT_EQ(r->report.markers[2].frames_filled, 0);
  EXPECT_EQ(r->record.channels(), 9);
  EXPECT_EQ(r->record.samples(), truth.frames());
  EXPECT_NE(repair_summary(r->report).find("dropped"), std::string::npos);
  // Allowed to fill 0.5 s: filled, and said so.
  o.max_gap = 0.5;
  r = repair_markers(t, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->report.markers[2].dropped);
  EXPECT_EQ(r->report.markers[2].frames_filled, 50);
  // Every marker lost over the same 0.5 s: the record is the longer side, not a bridge.
  for (int k = 400; k < 450; ++k) t.xyz.row(k).setConstant(kNaN);
  o.max_gap = 0.1;
  r = repair_markers(t, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->report.first_frame, 450);
  EXPECT_EQ(r->report.last_frame, truth.frames() - 1);
  EXPECT_EQ(r->record.samples(), truth.frames() - 450);
  EXPECT_EQ(r->record.t.front(), truth.t[450]);
  // Lost almost everywhere: refused, saying how long the best run was.
  for (int k = 0; k < t.frames(); ++k)
    if (k % 50 < 30) t.xyz.row(k).setConstant(kNaN);
  r = repair_markers(t, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("longest"), std::string::npos) << r.error().message;
}

TEST(MocapExport, TheEstimateFromAnExportWithDropoutsIsTheCleanRecordsWithinItsSigma) {
  const MarkerTrack truth = swinging_plate(20.0);
  MarkerTrack dirty = truth;
  DropoutSettings d;
  d.gaps = 40;
  d.swaps = 10;
  add_dropouts(dirty, d);
  // 0.1 mm of noise on every coordinate, the same in both.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-4);
  MarkerTrack noisy = truth;
  for (int k = 0; k < noisy.frames(); ++k)
    for (int c = 0; c < 12; ++c) {
      noisy.xyz(k, c) += noise(rng);
      if (std::isfinite(dirty.xyz(k, c))) dirty.xyz(k, c) = noisy.xyz(k, c);
    }
  const Result<ImportedRecord> clean = import_record(format_nexus_trajectories(noisy), "clean");
  const Result<ImportedRecord> in = import_record(format_nexus_trajectories(dirty, '\t'), "dirty");
  ASSERT_TRUE(clean && in);
  PencilOptions po;
  po.max_modes = 2;  // (the roll's second harmonic in the markers' heights is a third line)
  const FrequencyEstimate a = estimate_pencil(clean->record, po), b = estimate_pencil(in->record, po);
  ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
  ASSERT_EQ(a.modes.size(), 2u);
  ASSERT_EQ(b.modes.size(), 2u);
  const double truth_hz[2] = {1.6, 1.97};
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(b.modes[j].frequency_hz, a.modes[j].frequency_hz, 2 * a.modes[j].uncertainty_hz) << j;
    EXPECT_NEAR(b.modes[j].frequency_hz, truth_hz[j], 4 * b.modes[j].uncertainty_hz) << j;
  }
}

TEST(MocapExport, MotiveAndQualisysExportsAreRead) {
  const std::string motive =
      "Format Version,1.23,Take Name,Take 1,Capture Frame Rate,120.000000,Export Frame Rate,100.000000,Capture "
      "Start Time,2025-03-01 10.00.00.000 AM,Total Frames in Take,3,Total Exported Frames,3,Rotation "
      "Type,Quaternion,Length Units,Meters,Coordinate Space,Global\n"
      "\n"
      ",Type,Rigid Body,Rigid Body,Rigid Body,Marker,Marker,Marker,Marker,Marker,Marker\n"
      ",Name,plate,plate,plate,plate:m1,plate:m1,plate:m1,plate:m2,plate:m2,plate:m2\n"
      ",ID,1,1,1,2,2,2,3,3,3\n"
      ",,Position,Position,Position,Position,Position,Position,Position,Position,Position\n"
      "Frame,Time (Seconds),X,Y,Z,X,Y,Z,X,Y,Z\n"
      "0,0.000000,0,0,1,0.1,0.2,1.3,0.4,0.5,1.6\n"
      "1,0.010000,0,0,1,,,,0.41,0.51,1.61\n"
      "2,0.020000,0,0,1,0.12,0.22,1.32,0.42,0.52,1.62\n";
  EXPECT_EQ(detect_export_format(motive), "motive");
  Result<MarkerTrack> t = parse_mocap_export(motive);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->markers.size(), 2u);  // the markers, not the rigid body's pivot
  EXPECT_EQ(t->markers[1], "plate:m2");
  EXPECT_EQ(t->rate, 100.0);
  EXPECT_FALSE(t->seen(1, 0));
  EXPECT_NEAR(t->xyz(2, 5), 1.62, 1e-15);
  EXPECT_NEAR(t->t[1], 0.01, 1e-15);

  const std::string qualisys =
      "NO_OF_FRAMES\t3\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t2\nFREQUENCY\t100\nNO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0\n"
      "DESCRIPTION\t--\nTIME_STAMP\t2025-03-01, 10:00:00\nDATA_INCLUDED\t3D\nMARKER_NAMES\tm1\tm2\n"
      "Frame\tTime\tm1 X\tm1 Y\tm1 Z\tm2 X\tm2 Y\tm2 Z\n"
      "1\t0.00000\t100.0\t200.0\t1300.0\t400.0\t500.0\t1600.0\n"
      "2\t0.01000\t0.000\t0.000\t0.000\t401.0\t501.0\t1601.0\n"
      "3\t0.02000\t102.0\t202.0\t1302.0\t402.0\t502.0\t1602.0\n";
  EXPECT_EQ(detect_export_format(qualisys), "qualisys");
  t = parse_mocap_export(qualisys);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->markers.size(), 2u);
  EXPECT_FALSE(t->seen(1, 0));  // QTM's 0 0 0
  EXPECT_NEAR(t->xyz(2, 5), 1.602, 1e-15);
}

TEST(MocapExport, BadExportsAreRefusedNamingTheLine) {
  const std::string head = "Trajectories\n100\n,,a,,,b,,\nFrame,Sub Frame,X,Y,Z,X,Y,Z\n,,mm,mm,mm,mm,mm,mm\n";
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {head + "1,0,1,2,3,4,5,6\n2,0,1,2,x3,4,5,6\n", "line 7, a Z: 'x3' is not a number"},
      {"Trajectories\n100\n,,a,,\nFrame,Sub Frame,X,Y,Z\n,,deg,deg,deg\n1,0,1,2,3\n", "line 5, column 3: unit 'deg'"},
      {"Trajectories\nfast\n,,a,,\nFrame,Sub Frame,X,Y,Z\n,,mm,mm,mm\n1,0,1,2,3\n", "line 2: the rate 'fast'"},
      {"Trajectories\n100\n,,a,,\nFrame,Sub Frame,X,Z,Y\n,,mm,mm,mm\n1,0,1,2,3\n",
       "line 4, column 3: expected X, Y, Z"},
      {head + "1,0,1,2,3,4,5,6\n1,0,1,2,3,4,5,6\n", "line 7: frame 1 does not follow frame 1"},
      {head + "1,0,1,2,3,4,5,6,7\n", "line 6: 9 cells"},
      {"Devices\n1000\n,,a\n", "no 'Trajectories' section"},
  };
  for (const Case& c : cases) {
    const Result<MarkerTrack> t = parse_mocap_export(c.text);
    ASSERT_FALSE(t) << c.expect;
    EXPECT_NE(t.error().message.find(c.expect), std::string::npos) << t.error().message;
  }
  // Through the one door: the file's name first.
  const Result<ImportedRecord> r = import_record(cases[0].text, "lab.csv");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message.rfind("lab.csv: ", 0), 0u) << r.error().message;
}

}  // namespace
}  // namespace cdpr::host
