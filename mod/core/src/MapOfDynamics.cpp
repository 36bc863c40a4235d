#include "lhmp/mod/MapOfDynamics.hpp"

#include <cmath>
#include <string>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp {
namespace {

void checkPoint(double x, double y, double t, const char* who) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(t))
    throw InvalidArgument(std::string(who) + ": query point (x=" + formatNumber(x) +
                          ", y=" + formatNumber(y) + ", t=" + formatNumber(t) + ") must be finite");
}

}  // namespace

std::optional<Mixture> MapOfDynamics::query(double x_m, double y_m, double t_s) const {
  checkPoint(x_m, y_m, t_s, "MapOfDynamics::query");
  return doQuery(x_m, y_m, t_s);
}

std::vector<std::optional<Mixture>> MapOfDynamics::queryBatch(
    const std::vector<QueryPoint>& points) const {
  for (const auto& p : points) checkPoint(p.x_m, p.y_m, p.t_s, "MapOfDynamics::queryBatch");
  return doQueryBatch(points);
}

std::optional<double> MapOfDynamics::logLikelihood(double x_m, double y_m, double t_s,
                                                   const Velocity& v) const {
  checkPoint(x_m, y_m, t_s, "MapOfDynamics::logLikelihood");
  if (!std::isfinite(v.speed_mps) || !std::isfinite(v.heading_rad))
    throw InvalidArgument("MapOfDynamics::logLikelihood: velocity must be finite");
  return doLogLikelihood(x_m, y_m, t_s, v);
}

std::optional<Velocity> MapOfDynamics::sample(double x_m, double y_m, double t_s, Rng& rng) const {
  checkPoint(x_m, y_m, t_s, "MapOfDynamics::sample");
  return doSample(x_m, y_m, t_s, rng);
}

std::optional<double> MapOfDynamics::intensity(double x_m, double y_m, double t_s) const {
  checkPoint(x_m, y_m, t_s, "MapOfDynamics::intensity");
  return doIntensity(x_m, y_m, t_s);
}

std::vector<CandidateLocation> MapOfDynamics::candidateLocations(double x_m, double y_m, double t_s,
                                                                 double r_m) const {
  checkPoint(x_m, y_m, t_s, "MapOfDynamics::candidateLocations");
  if (!(std::isfinite(r_m) && r_m > 0.0))
    throw InvalidArgument("MapOfDynamics::candidateLocations: r = " + formatNumber(r_m) +
                          "; must be > 0");
  return doCandidateLocations(x_m, y_m, t_s, r_m);
}

std::vector<std::optional<Mixture>> MapOfDynamics::doQueryBatch(
    const std::vector<QueryPoint>& points) const {
  std::vector<std::optional<Mixture>> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(doQuery(p.x_m, p.y_m, p.t_s));
  return out;
}

std::optional<double> MapOfDynamics::doLogLikelihood(double x_m, double y_m, double t_s,
                                                     const Velocity& v) const {
  const auto m = doQuery(x_m, y_m, t_s);
  if (!m) return std::nullopt;
  return m->logPdfFloored(v.speed_mps, v.heading_rad);
}

std::optional<Velocity> MapOfDynamics::doSample(double x_m, double y_m, double t_s,
                                                Rng& rng) const {
  const auto m = doQuery(x_m, y_m, t_s);
  if (!m) return std::nullopt;
  return m->sample(rng);
}

}  // namespace lhmp
