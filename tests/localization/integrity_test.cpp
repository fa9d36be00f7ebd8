#include "perennial/localization/integrity.hpp"

#include <gtest/gtest.h>

#include "perennial/core/error.hpp"

namespace perennial::localization {
namespace {

MatchEvidence good(double index = 0.6, double fixed = 0.2) {
  MatchEvidence e;
  e.index = index;
  e.above_threshold = true;
  e.fixed_share = fixed;
  return e;
}

TEST(IntegrityMonitor, TracksWhileTheMatchesAreGood) {
  IntegrityMonitor m;
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(m.assess(good(0.55 + 0.01 * (i % 5))).state, IntegrityState::kTracking);
  ASSERT_TRUE(m.baseline_index().has_value());
  EXPECT_NEAR(*m.baseline_index(), 0.57, 0.011);
}

TEST(IntegrityMonitor, AChangedMapWithFixedStructuresInPlaceIsOutOfDateNotLost) {
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) m.assess(good());
  // New cars everywhere: the index collapses, but the share of the scan on buildings and posts holds.
  for (int i = 0; i < 30; ++i) {
    MatchEvidence e = good(0.08, 0.18);
    e.above_threshold = false;
    const auto a = m.assess(e);
    EXPECT_EQ(a.state, IntegrityState::kMapOutOfDate) << i;
    EXPECT_FALSE(a.suspicious);
  }
  EXPECT_EQ(m.assess(good()).state, IntegrityState::kTracking);
}

TEST(IntegrityMonitor, IndexAndFixedStructuresDroppingTogetherMeansLostWithTheReason) {
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) m.assess(good());
  IntegrityAssessment a;
  for (std::size_t i = 0; i < IntegrityOptions{}.lost_after; ++i) {
    EXPECT_NE(m.state(), IntegrityState::kLost) << i;
    MatchEvidence e = good(0.05, 0.01);
    e.above_threshold = false;
    a = m.assess(e);
    EXPECT_TRUE(a.suspicious);
  }
  EXPECT_EQ(a.state, IntegrityState::kLost);
  EXPECT_NE(a.reason.find("fixed-structure"), std::string::npos) << a.reason;
  // Lost stays lost until a recovery, whatever the next matches say.
  EXPECT_EQ(m.assess(good()).state, IntegrityState::kLost);
  m.recovered();
  EXPECT_EQ(m.assess(good()).state, IntegrityState::kTracking);
}

TEST(IntegrityMonitor, GateRefusalsOrAFarGpsFixMakeItLost) {
  for (int kind = 0; kind < 2; ++kind) {
    IntegrityMonitor m;
    for (int i = 0; i < 20; ++i) m.assess(good());
    for (int i = 0; i < 10 && m.state() != IntegrityState::kLost; ++i) {
      MatchEvidence e = good();
      if (kind == 0)
        e.gate_refused = true;
      else {
        e.gps_distance_m = 4.0;
        e.gps_sigma_m = 0.05;
      }
      m.assess(e);
    }
    EXPECT_EQ(m.state(), IntegrityState::kLost) << kind;
    EXPECT_NE(m.lost_reason().find(kind == 0 ? "gate" : "GPS"), std::string::npos) << m.lost_reason();
  }
  // A GPS fix 0.5 m off (a float fix) is not evidence of anything.
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) {
    MatchEvidence e = good();
    e.gps_distance_m = 0.5;
    e.gps_sigma_m = 0.3;
    EXPECT_FALSE(m.assess(e).suspicious);
  }
}

TEST(IntegrityMonitor, FewFixedStructuresAloneAreNotEvidence) {
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) m.assess(good());
  // A corner of the lot with one post in view: the share on fixed cells falls, the index passes.
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(m.assess(good(0.25, 0.01)).suspicious) << i;
  EXPECT_NE(m.state(), IntegrityState::kLost);
}

TEST(IntegrityMonitor, OneBadMatchAmongGoodOnesIsNotLost) {
  IntegrityMonitor m;
  for (int i = 0; i < 100; ++i) {
    MatchEvidence e = good();
    if (i % 3 == 0) e.gate_refused = true;  // 2 of any 6: never lost_after (4) of lost_window (6)
    EXPECT_NE(m.assess(e).state, IntegrityState::kLost) << i;
  }
}

TEST(IntegrityMonitor, ScansThatDoNotOverlapAtTheMatchedMotionMeanLostEvenWhenTheMapAgrees) {
  // A kidnapping along a row of look-alike structures: index and fixed share stay as usual, only the
  // scans of consecutive matches, placed by the matches, stop overlapping.
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) {
    MatchEvidence e = good();
    e.scan_overlap = 0.93 + 0.01 * (i % 4);
    m.assess(e);
  }
  ASSERT_TRUE(m.baseline_overlap().has_value());
  EXPECT_NEAR(*m.baseline_overlap(), 0.945, 0.011);
  // Measured during the simulated kidnapping: 0.40, 0.38, 0.44, 0.58, 0.40 ...: one of them passes
  // (0.58 > 0.5 * 0.945); it must not wipe the evidence of the others.
  const double overlaps[] = {0.40, 0.38, 0.44, 0.58, 0.40};
  IntegrityAssessment a;
  for (double o : overlaps) {
    MatchEvidence e = good();
    e.scan_overlap = o;
    a = m.assess(e);
    EXPECT_EQ(a.suspicious, o < 0.5 * 0.945) << o;
  }
  EXPECT_EQ(a.state, IntegrityState::kLost);
  EXPECT_NE(a.reason.find("scan overlap"), std::string::npos) << a.reason;
  EXPECT_NE(a.reason.find("4 of the last 6"), std::string::npos) << a.reason;
}

TEST(IntegrityMonitor, OverlapWithoutABaselineOrAPreviousScanIsNotEvidence) {
  IntegrityMonitor m;
  for (int i = 0; i < 20; ++i) {
    MatchEvidence e = good();
    if (i > 3) e.scan_overlap = 0.05;  // no baseline yet: the first overlaps are all low
    EXPECT_FALSE(m.assess(e).suspicious) << i;
    if (i >= 3 + static_cast<int>(IntegrityOptions{}.baseline_min)) break;
  }
  IntegrityOptions bad;
  bad.lost_window = 2;  // fewer than lost_after
  EXPECT_THROW(IntegrityMonitor{bad}, OptionsError);
  bad = {};
  bad.overlap_drop_ratio = 1.5;
  EXPECT_THROW(IntegrityMonitor{bad}, OptionsError);
}

}  // namespace
}  // namespace perennial::localization
