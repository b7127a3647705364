// The reduced concealed-effect set (the full one: validation/validate_diagnosis, its
// table in the README). Each case hides one effect in a synthetic recording of a
// calibration test (SSLA20), written to a file; the diagnosis reads only the file. It
// must name an in-library effect with confidence, recover its magnitude within the
// reported 95 % interval and improve the fit in the located range by at least half; on a
// null recording it must claim nothing (also when the specimen's modulus is 15 % off the
// parameter file's: a mis-calibration the baseline's refit absorbs); on strain stiffening
// (not in the library) it must not name a candidate with confidence.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "diagnosis/synthetic/concealed_effect_set.hpp"

using namespace bg::diagnosis;

namespace {
CaseOutcome run(const std::string& test, const std::string& effect, std::uint64_t seed, int repeats = 1,
                double noise = 0.01, double modulus_variation = 0.03) {
  bg::fem::CalibrationSettings cs;
  cs.rotation_grip_fraction = 0.2;
  DiagnosisSettings ds;
  std::string dir = ::testing::TempDir() + "/bg_concealed_" + test + "_" + effect + "_" + std::to_string(seed);
  for (char& c : dir)
    if (c == ' ') c = '_';
  return run_concealed_case({test, effect, seed, repeats, noise, modulus_variation}, std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm",
                            cs, ds, dir);
}
void expect_identified(const CaseOutcome& o) {
  EXPECT_TRUE(o.correct) << o.c.test << " / " << o.c.effect << ": " << o.verdict << " " << o.named;
  EXPECT_TRUE(o.magnitude_ok) << o.c.test << " / " << o.c.effect;
  for (std::size_t j = 0; j < o.truth.size() && j < o.fitted.size(); ++j)
    EXPECT_NEAR(o.fitted[j].second, o.truth[j].second, 1.96 * o.sigma[j].second) << o.truth[j].first;
  EXPECT_TRUE(o.improved) << "improvement " << o.improvement;
}
}  // namespace

TEST(ConcealedEffects, SingleRibPlasticity) { expect_identified(run("single rib", "rib plasticity", 21)); }
TEST(ConcealedEffects, SingleRibGripSlackThreeRepeats) { expect_identified(run("single rib", "grip slack", 22, 3)); }
TEST(ConcealedEffects, SingleJunctionPlasticity) { expect_identified(run("single junction", "rib plasticity", 23)); }
TEST(ConcealedEffects, RotationPlay) { expect_identified(run("in-plane rotation", "grip slack", 24)); }
// seed 1389: the validation set's one junction-yield case at this noise (1 %), scatter
// (3 %) and one repeat (the set: 15 of 19 named cases with both values inside their 95 %
// intervals, the misses at 2.0-2.4 sigma; the README's table)
TEST(ConcealedEffects, RotationJunctionYield) {
  expect_identified(run("in-plane rotation", "junction rotation yield", 1389));
}

TEST(ConcealedEffects, NullRecordingsClaimNothing) {
  for (const auto& t : {"single rib", "in-plane rotation"}) {
    const CaseOutcome o = run(t, "none", 25);
    EXPECT_TRUE(o.correct) << t << ": " << o.verdict << " " << o.named;
    EXPECT_EQ(o.named, "") << t;
  }
}

TEST(ConcealedEffects, MiscalibrationIsNotMissingPhysics) {
  // the specimen's modulus scattered by 15 %: this seed draws one well off the
  // parameter file's (checked below), which the baseline's refit absorbs
  const CaseOutcome o = run("single rib", "none", 26, 1, 0.01, 0.15);
  EXPECT_GT(std::abs(o.refit_change), 0.05) << "the case must be a mis-calibration";
  EXPECT_TRUE(o.correct) << o.verdict;
}

TEST(ConcealedEffects, OutOfLibraryEffectIsNotNamedWithConfidence) {
  const CaseOutcome o = run("single rib", "strain stiffening", 27);
  EXPECT_TRUE(o.correct) << o.verdict << " " << o.named;
  EXPECT_FALSE(o.confident);
  EXPECT_NE(o.verdict, "no significant mismatch");  // something is found, and said to remain
}
