#pragma once
// One conformance suite for every map of dynamics: the contract of lhmp::MapOfDynamics
// (mod/core/include/lhmp/mod/MapOfDynamics.hpp, docs/math.md) checked the same way on each
// backend, as OMPL's tests/base/StateSpaceTest.h is run on every state space.
//
// A backend joins with one ModFactory (a name, its declared capabilities and a make() that builds a
// small map with its on-map and off-map points and its writer) and one INSTANTIATE_TEST_SUITE_P
// (tests/conformance/ModConformanceTest.cpp, tests/README.md). A property a backend legitimately
// lacks is declared in its ModCapabilities, and the suite then checks the documented alternative
// (e.g. a heading-only backend's query() is std::nullopt everywhere and its density ignores the
// speed): nothing is skipped silently.
//
// Include this header in exactly one translation unit of a test executable (it defines tests).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/mod/Mixture.hpp"

namespace lhmp::test {

/// What a backend declares about itself. Each flag selects which of two documented behaviours the
/// suite checks; both sides are checked, neither is skipped.
struct ModCapabilities {
  /// true: query() answers with mixtures and logLikelihood() is their floored logPdf. false
  /// (heading-only backends, STeF): query() and queryBatch() answer std::nullopt everywhere and
  /// hasMixtures() is false (MapOfDynamics.hpp).
  bool mixtures = true;
  /// true: the density depends on the speed and sampled speeds are finite and ≥ 0. false
  /// (heading-only backends): the density is the same for every speed and sampled speeds are NaN.
  bool speed = true;
  /// true: intensity() answers wherever the map has information (CLiFF's motion ratio p ∈ [0, 1]).
  /// false: the backend does not model it and intensity() is std::nullopt everywhere.
  bool intensity = false;
};

/// One map under test, built by a factory.
struct ModInstance {
  std::shared_ptr<const MapOfDynamics> map;
  /// Points where the map has information (it answers logLikelihood() and sample()).
  std::vector<QueryPoint> on_map;
  /// Points where it has none (far outside its bounds, no location within the radius).
  std::vector<QueryPoint> off_map;
  /// Largest difference allowed between queryBatch() and query() (every mixture number) and
  /// between the backend's batched and single log-likelihoods [nats]; 0 = identical.
  double batch_tolerance = 0.0;
  /// The backend's own batched log-likelihood (NemoMap::logLikelihoodBatch), empty if it has none.
  /// Documented: off the map it scores the "not found" value −kMaxNll, and it throws
  /// InvalidArgument for non-finite input.
  std::function<std::vector<double>(const std::vector<QueryPoint>&, const std::vector<Velocity>&)>
      log_likelihood_batch;
  /// Writes the map with the backend's own writer into the (existing, empty) folder and returns the
  /// file lhmp::io::loadMap() reads it back from, with no format given.
  std::function<std::string(const std::filesystem::path& dir)> save;
  io::MapLoadOptions load_options;
};

struct ModFactory {
  std::string name;
  ModCapabilities capabilities;
  std::function<ModInstance()> make;
};

inline void PrintTo(const ModFactory& f, std::ostream* os) { *os << f.name; }

namespace conformance {

/// Fixed seeds of the suite (printed with every failure through SCOPED_TRACE).
inline constexpr std::uint64_t kSeed = 190219;
/// Velocities scored per point.
inline constexpr int kVelocitiesPerPoint = 4;
/// The suite needs this many points on and off the map, so that no check passes vacuously.
inline constexpr std::size_t kMinOnMap = 8, kMinOffMap = 3;
/// A speed far beyond any pedestrian's [m/s]: every backend that models speed scores its density
/// below 1e−12 there, so logLikelihood() is exactly the floor −kMaxNll (docs/math.md, floors).
inline constexpr double kFarSpeed_mps = 1e3;
/// θ and θ + 2πk differ by the rounding of θ + 2πk (|k| ≤ 2: ≤ 4 ulp of 4π ≈ 7e−15 rad); through
/// a density with σ_θ ≥ 0.01 rad that is ≤ 7e−15 · π / 1e−4 ≈ 2e−10 nats. (docs/math.md: the
/// residual is wrapped once into [−π, π], so the density is exactly 2π-periodic up to rounding.)
inline constexpr double kPeriodTolerance = 1e-9;
/// logLikelihood() and query()->logPdfFloored() are the same double formula (docs/math.md);
/// allowed: a different summation order, a few ulp of a log-density of order 10.
inline constexpr double kSameFormulaTolerance = 1e-12;
/// Threads and repetitions of the concurrency check.
inline constexpr int kThreads = 4, kRepetitions = 3;
/// Draws per point and seed in the sampling check.
inline constexpr int kDrawsPerPoint = 5;

inline std::string describe(const QueryPoint& p) {
  return "(x=" + std::to_string(p.x_m) + ", y=" + std::to_string(p.y_m) +
         ", t=" + std::to_string(p.t_s) + ")";
}

/// kVelocitiesPerPoint velocities per point, seeded: speeds U(0, 2.5) m/s, headings U(0, 2π).
inline std::vector<Velocity> velocitiesFor(std::size_t n_points, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> us(0.0, 2.5), uh(0.0, kTwoPi);
  std::vector<Velocity> v(n_points * kVelocitiesPerPoint);
  for (auto& e : v) {
    e.speed_mps = us(rng);
    e.heading_rad = uh(rng);
  }
  return v;
}

/// Bitwise-identical answers (NaN equal to NaN: heading-only samples have NaN speed).
inline bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
inline bool same(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}
inline bool same(const std::optional<Velocity>& a, const std::optional<Velocity>& b) {
  return a.has_value() == b.has_value() &&
         (!a || (same(a->speed_mps, b->speed_mps) && same(a->heading_rad, b->heading_rad)));
}
inline bool near(const std::optional<Mixture>& a, const std::optional<Mixture>& b, double tol) {
  return a.has_value() == b.has_value() && (!a || a->isApprox(*b, tol));
}

inline std::string show(const std::optional<Mixture>& m) {
  if (!m) return "no information";
  std::ostringstream s;
  s << *m;
  return s.str();
}

/// Every answer of a map at a set of points, for comparing two maps or two threads.
struct Answers {
  std::vector<std::optional<Mixture>> query, batch;
  std::vector<std::optional<double>> log_likelihood, intensity;
  std::vector<std::optional<Velocity>> sample;
  std::vector<double> log_likelihood_batch;
};

/// query, logLikelihood (one velocity per point), sample (Rng(seed + i) per point), intensity at
/// every point; with_batch: also queryBatch and the backend's batched log-likelihood.
inline Answers answers(const ModInstance& m, const MapOfDynamics& map,
                       const std::vector<QueryPoint>& pts, const std::vector<Velocity>& vel,
                       bool with_batch) {
  Answers a;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    a.query.push_back(map.query(p.x_m, p.y_m, p.t_s));
    a.log_likelihood.push_back(map.logLikelihood(p.x_m, p.y_m, p.t_s, vel[i]));
    Rng rng(kSeed + i);
    a.sample.push_back(map.sample(p.x_m, p.y_m, p.t_s, rng));
    a.intensity.push_back(map.intensity(p.x_m, p.y_m, p.t_s));
  }
  if (with_batch) {
    a.batch = map.queryBatch(pts);
    if (m.log_likelihood_batch) a.log_likelihood_batch = m.log_likelihood_batch(pts, vel);
  }
  return a;
}

/// A fresh empty folder for the running test.
inline std::filesystem::path freshDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  const auto dir = std::filesystem::temp_directory_path() /
                   ("lhmp_conformance_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace conformance

class ModConformance : public ::testing::TestWithParam<ModFactory> {
 protected:
  void SetUp() override {
    caps_ = GetParam().capabilities;
    m_ = GetParam().make();
    ASSERT_TRUE(m_.map) << GetParam().name << ": the factory made no map";
    ASSERT_GE(m_.on_map.size(), conformance::kMinOnMap) << GetParam().name;
    ASSERT_GE(m_.off_map.size(), conformance::kMinOffMap) << GetParam().name;
  }

  /// On-map and off-map points interleaved (batches mix both).
  std::vector<QueryPoint> allPoints() const {
    std::vector<QueryPoint> pts;
    const std::size_t n = std::max(m_.on_map.size(), m_.off_map.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (i < m_.on_map.size()) pts.push_back(m_.on_map[i]);
      if (i < m_.off_map.size()) pts.push_back(m_.off_map[i]);
    }
    return pts;
  }

  const MapOfDynamics& map() const { return *m_.map; }

  ModCapabilities caps_;
  ModInstance m_;
};

// queryBatch() answers points[i] with query(points[i]) (MapOfDynamics.hpp: "same contract"), on
// and off the map, in order; the backend's batched log-likelihood agrees with logLikelihood().
TEST_P(ModConformance, BatchQueryEqualsSingleQueries) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const auto pts = allPoints();
  const auto batch = map().queryBatch(pts);
  ASSERT_EQ(batch.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto single = map().query(pts[i].x_m, pts[i].y_m, pts[i].t_s);
    EXPECT_TRUE(near(batch[i], single, m_.batch_tolerance))
        << "point " << i << " " << describe(pts[i]) << "\n batch:  " << show(batch[i])
        << "\n single: " << show(single);
  }
  EXPECT_TRUE(map().queryBatch({}).empty());
  if (!m_.log_likelihood_batch) return;  // the interface has no batched log-likelihood
  std::vector<Velocity> vel = velocitiesFor(pts.size(), kSeed);
  vel.resize(pts.size());
  const auto ll = m_.log_likelihood_batch(pts, vel);
  ASSERT_EQ(ll.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto single = map().logLikelihood(pts[i].x_m, pts[i].y_m, pts[i].t_s, vel[i]);
    // Off the map the batch scores the "not found" value (NemoMap.hpp).
    const double expected = single ? *single : -DensityFloors::kMaxNll;
    EXPECT_NEAR(ll[i], expected, m_.batch_tolerance) << "point " << i << " " << describe(pts[i]);
  }
}

// logLikelihood() = log max(p(v), 1e−12) of query()'s mixture (docs/math.md, floors;
// Mixture::logPdfFloored): never below −kMaxNll, and exactly that far from every mode. A
// heading-only backend answers query() with std::nullopt everywhere, and its logLikelihood() is
// floored the same way.
TEST_P(ModConformance, LogLikelihoodIsTheFlooredLogPdfOfTheQuery) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  EXPECT_EQ(map().hasMixtures(), caps_.mixtures);
  const auto vel = velocitiesFor(m_.on_map.size(), kSeed);
  for (std::size_t i = 0; i < m_.on_map.size(); ++i) {
    const auto& p = m_.on_map[i];
    const auto q = map().query(p.x_m, p.y_m, p.t_s);
    if (caps_.mixtures) {
      ASSERT_TRUE(q) << describe(p) << ": no mixture on the map";
    } else {
      EXPECT_FALSE(q) << describe(p) << ": a heading-only backend answered a mixture";
    }
    for (int k = 0; k < kVelocitiesPerPoint; ++k) {
      const Velocity& v = vel[i * kVelocitiesPerPoint + k];
      const auto ll = map().logLikelihood(p.x_m, p.y_m, p.t_s, v);
      ASSERT_TRUE(ll) << describe(p);
      EXPECT_TRUE(std::isfinite(*ll)) << describe(p);
      EXPECT_GE(*ll, -DensityFloors::kMaxNll) << describe(p);
      if (caps_.mixtures) {
        EXPECT_NEAR(*ll, q->logPdfFloored(v.speed_mps, v.heading_rad), kSameFormulaTolerance)
            << describe(p) << " v=(" << v.speed_mps << ", " << v.heading_rad << ")";
        EXPECT_NEAR(*ll, std::max(q->logPdf(v), -DensityFloors::kMaxNll), kSameFormulaTolerance)
            << describe(p);
      }
    }
    if (caps_.speed) {
      const auto far = map().logLikelihood(p.x_m, p.y_m, p.t_s, {kFarSpeed_mps, 1.0});
      ASSERT_TRUE(far);
      EXPECT_EQ(*far, -DensityFloors::kMaxNll) << describe(p) << ": not floored at 1000 m/s";
    }
  }
}

// No information (std::nullopt) off the map from every query, batch included; information from
// logLikelihood() and sample() (and query() for mixture backends) on it. intensity() answers
// on the map only where the backend models it.
TEST_P(ModConformance, NoInformationOffTheMap) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  Rng rng(kSeed);
  for (const auto& p : m_.off_map) {
    EXPECT_FALSE(map().query(p.x_m, p.y_m, p.t_s)) << describe(p);
    EXPECT_FALSE(map().logLikelihood(p.x_m, p.y_m, p.t_s, {1.0, 0.5})) << describe(p);
    EXPECT_FALSE(map().sample(p.x_m, p.y_m, p.t_s, rng)) << describe(p);
    EXPECT_FALSE(map().intensity(p.x_m, p.y_m, p.t_s)) << describe(p);
  }
  for (const auto& b : map().queryBatch(m_.off_map)) EXPECT_FALSE(b) << show(b);
  for (const auto& p : m_.on_map) {
    EXPECT_EQ(map().query(p.x_m, p.y_m, p.t_s).has_value(), caps_.mixtures) << describe(p);
    EXPECT_TRUE(map().logLikelihood(p.x_m, p.y_m, p.t_s, {1.0, 0.5})) << describe(p);
    EXPECT_TRUE(map().sample(p.x_m, p.y_m, p.t_s, rng)) << describe(p);
    const auto in = map().intensity(p.x_m, p.y_m, p.t_s);
    EXPECT_EQ(in.has_value(), caps_.intensity) << describe(p);
    if (in) {
      EXPECT_GE(*in, 0.0) << describe(p);
      EXPECT_LE(*in, 1.0) << describe(p);
    }
  }
  // What predictor.min_coverage asks before it runs (checkMinCoverage).
  EXPECT_EQ(map().hasIntensity(), caps_.intensity);
}

// NaN or ±inf in x, y or t throws InvalidArgument from every query (MapOfDynamics.hpp), and so
// does a non-finite velocity in logLikelihood(); never an answer.
TEST_P(ModConformance, NonFiniteInputThrows) {
  using namespace conformance;
  const QueryPoint good = m_.on_map.front();
  Rng rng(kSeed);
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    for (int coord = 0; coord < 3; ++coord) {
      QueryPoint p = good;
      (coord == 0 ? p.x_m : coord == 1 ? p.y_m : p.t_s) = bad;
      SCOPED_TRACE(describe(p));
      EXPECT_THROW(map().query(p.x_m, p.y_m, p.t_s), InvalidArgument);
      EXPECT_THROW(map().queryBatch({good, p}), InvalidArgument);
      EXPECT_THROW(map().logLikelihood(p.x_m, p.y_m, p.t_s, {1.0, 0.5}), InvalidArgument);
      EXPECT_THROW(map().sample(p.x_m, p.y_m, p.t_s, rng), InvalidArgument);
      EXPECT_THROW(map().intensity(p.x_m, p.y_m, p.t_s), InvalidArgument);
      if (m_.log_likelihood_batch) {
        EXPECT_THROW(m_.log_likelihood_batch({good, p}, {{1.0, 0.5}, {1.0, 0.5}}), InvalidArgument);
      }
    }
    SCOPED_TRACE("velocity component " + std::to_string(bad));
    EXPECT_THROW(map().logLikelihood(good.x_m, good.y_m, good.t_s, {bad, 0.5}), InvalidArgument);
    EXPECT_THROW(map().logLikelihood(good.x_m, good.y_m, good.t_s, {1.0, bad}), InvalidArgument);
    if (m_.log_likelihood_batch) {
      EXPECT_THROW(m_.log_likelihood_batch({good}, {{1.0, bad}}), InvalidArgument);
    }
  }
}

// The heading is an angle: the density at θ equals the density at θ ± 2π and θ + 4π, and every
// sampled heading lies in [0, 2π).
TEST_P(ModConformance, HeadingRepeatsEvery2Pi) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const auto vel = velocitiesFor(m_.on_map.size(), kSeed + 1);
  for (std::size_t i = 0; i < m_.on_map.size(); ++i) {
    const auto& p = m_.on_map[i];
    const auto q = map().query(p.x_m, p.y_m, p.t_s);
    for (int k = 0; k < kVelocitiesPerPoint; ++k) {
      const Velocity v = vel[i * kVelocitiesPerPoint + k];
      const auto ll = map().logLikelihood(p.x_m, p.y_m, p.t_s, v);
      ASSERT_TRUE(ll) << describe(p);
      for (const double turns : {-1.0, 1.0, 2.0}) {
        const Velocity w{v.speed_mps, v.heading_rad + turns * kTwoPi};
        const auto lw = map().logLikelihood(p.x_m, p.y_m, p.t_s, w);
        ASSERT_TRUE(lw) << describe(p);
        EXPECT_NEAR(*lw, *ll, kPeriodTolerance)
            << describe(p) << " θ=" << v.heading_rad << " + " << turns << "·2π";
        if (q) {  // unfloored: relative, as the rounding grows with the residual's size
          EXPECT_NEAR(q->logPdf(w), q->logPdf(v),
                      kPeriodTolerance * std::max(1.0, std::abs(q->logPdf(v))))
              << describe(p) << " θ=" << v.heading_rad << " + " << turns << "·2π (unfloored)";
        }
      }
    }
    Rng rng(kSeed + i);
    for (int d = 0; d < kDrawsPerPoint; ++d) {
      const auto s = map().sample(p.x_m, p.y_m, p.t_s, rng);
      ASSERT_TRUE(s) << describe(p);
      EXPECT_GE(s->heading_rad, 0.0) << describe(p);
      EXPECT_LT(s->heading_rad, kTwoPi) << describe(p);
    }
  }
}

// Sampling uses only the caller's generator: the same seed gives the same draws, draw for draw;
// another seed gives other draws. Speeds are finite and ≥ 0, or NaN for heading-only backends
// (MapOfDynamics.hpp: "callers keep their own speed").
TEST_P(ModConformance, SameSeedSameSample) {
  using namespace conformance;
  std::vector<std::optional<Velocity>> first;
  for (const std::uint64_t seed : {kSeed, kSeed + 1}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Rng a(seed), b(seed);
    std::vector<std::optional<Velocity>> draws;
    for (const auto& p : m_.on_map) {
      for (int d = 0; d < kDrawsPerPoint; ++d) {
        const auto sa = map().sample(p.x_m, p.y_m, p.t_s, a);
        const auto sb = map().sample(p.x_m, p.y_m, p.t_s, b);
        ASSERT_TRUE(sa && sb) << describe(p);
        EXPECT_TRUE(same(sa, sb)) << describe(p) << " draw " << d << ": (" << sa->speed_mps << ", "
                                  << sa->heading_rad << ") vs (" << sb->speed_mps << ", "
                                  << sb->heading_rad << ")";
        if (caps_.speed) {
          EXPECT_TRUE(std::isfinite(sa->speed_mps)) << describe(p);
          EXPECT_GE(sa->speed_mps, 0.0) << describe(p);
        } else {
          EXPECT_TRUE(std::isnan(sa->speed_mps)) << describe(p) << ": heading-only, speed NaN";
        }
        draws.push_back(sa);
      }
    }
    if (first.empty()) {
      first = draws;
    } else {
      std::size_t differ = 0;
      for (std::size_t i = 0; i < draws.size(); ++i) differ += same(draws[i], first[i]) ? 0 : 1;
      EXPECT_GT(differ, 0u) << "seeds " << kSeed << " and " << kSeed + 1 << " drew the same";
    }
  }
}

// The density depends on the speed exactly when the backend declares it (heading-only backends:
// the same density at every speed, the documented way to score them with any speed).
TEST_P(ModConformance, DensityDependsOnSpeedOnlyWhereDeclared) {
  using namespace conformance;
  std::size_t differ = 0;
  for (const auto& p : m_.on_map) {
    for (const double heading : {0.3, 2.0, 4.5}) {
      const auto ref = map().logLikelihood(p.x_m, p.y_m, p.t_s, {0.0, heading});
      ASSERT_TRUE(ref) << describe(p);
      for (const double speed : {0.6, 1.2, 2.5, 40.0}) {
        const auto ll = map().logLikelihood(p.x_m, p.y_m, p.t_s, {speed, heading});
        ASSERT_TRUE(ll) << describe(p);
        if (!caps_.speed) {
          EXPECT_EQ(*ll, *ref) << describe(p) << " speed " << speed;
        }
        differ += *ll != *ref ? 1 : 0;
      }
    }
  }
  if (caps_.speed) {
    EXPECT_GT(differ, 0u) << "declared to model speed, but no density changed";
  }
}

// All const methods are thread-safe (MapOfDynamics.hpp): kThreads threads querying the one object
// at once get exactly the single-threaded answers, batches and sampling included.
TEST_P(ModConformance, ConcurrentConstQueriesAgree) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const auto pts = allPoints();
  auto vel = velocitiesFor(pts.size(), kSeed + 2);
  vel.resize(pts.size());
  const Answers serial = answers(m_, map(), pts, vel, true);
  std::vector<std::vector<Answers>> got(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int r = 0; r < kRepetitions; ++r) got[t].push_back(answers(m_, map(), pts, vel, true));
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    for (int r = 0; r < kRepetitions; ++r) {
      const Answers& a = got[t][r];
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::string where = "thread " + std::to_string(t) + " repetition " +
                                  std::to_string(r) + " point " + describe(pts[i]);
        EXPECT_TRUE(near(a.query[i], serial.query[i], 0.0)) << where;
        EXPECT_TRUE(near(a.batch[i], serial.batch[i], 0.0)) << where;
        EXPECT_TRUE(same(a.log_likelihood[i], serial.log_likelihood[i])) << where;
        EXPECT_TRUE(same(a.sample[i], serial.sample[i])) << where;
        EXPECT_TRUE(same(a.intensity[i], serial.intensity[i])) << where;
      }
      EXPECT_EQ(a.log_likelihood_batch, serial.log_likelihood_batch) << "thread " << t;
    }
  }
}

// Written with the backend's own writer and read back by lhmp::io::loadMap() with no format given
// (content sniffing), the map gives the same answers: mixtures, log-likelihoods, seeded samples,
// intensities and time coverage.
TEST_P(ModConformance, SaveLoadSameAnswers) {
  using namespace conformance;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  ASSERT_TRUE(m_.save) << GetParam().name << ": every backend has a writer";
  const auto dir = freshDir();
  const std::string path = m_.save(dir);
  const auto loaded = io::loadMap(path, "", m_.load_options);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->typeName(), map().typeName());
  EXPECT_EQ(loaded->hasMixtures(), map().hasMixtures());
  const auto pts = allPoints();
  auto vel = velocitiesFor(pts.size(), kSeed + 3);
  vel.resize(pts.size());
  const Answers before = answers(m_, map(), pts, vel, false);
  const Answers after = answers(m_, *loaded, pts, vel, false);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::string where = "point " + describe(pts[i]);
    EXPECT_TRUE(near(after.query[i], before.query[i], 0.0))
        << where << "\n saved:  " << show(before.query[i]) << "\n loaded: " << show(after.query[i]);
    EXPECT_TRUE(same(after.log_likelihood[i], before.log_likelihood[i])) << where;
    EXPECT_TRUE(same(after.sample[i], before.sample[i])) << where;
    EXPECT_TRUE(same(after.intensity[i], before.intensity[i])) << where;
    EXPECT_EQ(loaded->coversTime(pts[i].t_s), map().coversTime(pts[i].t_s)) << where;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace lhmp::test
