#include "lhmp/nemo/NemoMap.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>
#include <numeric>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/Loss.hpp"

namespace lhmp::nemo {
namespace {

constexpr int kSubBatch = 512;  // points per forward pass of a batch query

}  // namespace

NemoMap::NemoMap(NemoModel model, int threads)
    : model_((model.validate(), std::move(model))), net_(model_.network), threads_(threads) {
  for (int k = 0; k < model_.memberCount(); ++k)
    members_.emplace_back(model_.memberParams(k).begin(), model_.memberParams(k).end());
}

int NemoMap::headDim() const { return net_.outputDim() * static_cast<int>(members_.size()); }

bool NemoMap::inBounds(double x_m, double y_m) const {
  const Normalization& nz = model_.normalization;
  return x_m >= nz.x_min && x_m <= nz.x_max && y_m >= nz.y_min && y_m <= nz.y_max;
}

std::optional<Mixture> NemoMap::decode(const float* out) const {
  const int J = model_.network.components, K = static_cast<int>(members_.size());
  const int D = net_.outputDim();
  std::vector<MixtureComponent> comps;
  comps.reserve(static_cast<std::size_t>(J * K));
  // A seed ensemble is the equal-weight mixture of its members' mixtures: every member's
  // component weights scaled by 1/K (each member's own weights sum to 1).
  for (int k = 0; k < K; ++k) appendComponents(out + k * D, 1.0 / K, comps);
  if (comps.empty()) return std::nullopt;
  return Mixture(std::move(comps));
}

void NemoMap::appendComponents(const float* out, double scale,
                               std::vector<MixtureComponent>& comps) const {
  const int J = model_.network.components;
  ComponentParams c[kMaxComponents];
  decodeComponents(out, J, c);
  for (int j = 0; j < J; ++j) {
    // A weight that underflows to 0 adds nothing to the density; Mixture needs positive weights.
    if (!(c[j].weight > 0.0) || !std::isfinite(c[j].weight)) continue;
    if (!std::isfinite(c[j].mu_rho) || !std::isfinite(c[j].mu_theta) ||
        !std::isfinite(c[j].var_rho) || !std::isfinite(c[j].var_theta) || !std::isfinite(c[j].r))
      continue;
    MixtureComponent m;
    m.weight = c[j].weight * scale;
    m.mean = Eigen::Vector2d(c[j].mu_rho, c[j].mu_theta);
    const double cov = c[j].r * std::sqrt(c[j].var_rho * c[j].var_theta);
    m.covariance << c[j].var_rho, cov, cov, c[j].var_theta;
    comps.push_back(m);
  }
}

void NemoMap::forEachSubBatch(
    const std::vector<QueryPoint>& points,
    const std::function<void(const std::size_t* idx, int m, const float* out)>& fn) const {
  const std::size_t n = points.size();
  if (n == 0) return;
  // Sort by time so that each sub-batch holds runs of equal times (one time column per run); ties
  // keep the input order, so the split is deterministic.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  bool sorted = true;
  for (std::size_t i = 1; i < n && sorted; ++i) sorted = points[i - 1].t_s <= points[i].t_s;
  if (!sorted) {
    std::vector<std::pair<double, std::size_t>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) keyed[i] = {points[i].t_s, i};
    std::sort(keyed.begin(), keyed.end());
    for (std::size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
  }
  const std::size_t n_sub = (n + kSubBatch - 1) / kSubBatch;
  const Normalization& nz = model_.normalization;
  const int K = static_cast<int>(members_.size()), D = net_.outputDim(), KD = headDim();
  parallelChunks(n_sub, n_sub < 4 ? 1 : threads_, [&](std::size_t b, std::size_t e, int) {
    Network<float>::Workspace ws;
    std::vector<float> joined(K == 1 ? 0 : static_cast<std::size_t>(kSubBatch) * KD);
    std::vector<float> xh(kSubBatch), yh(kSubBatch), tau;
    std::vector<int> ti(kSubBatch);
    tau.reserve(kSubBatch);
    for (std::size_t s = b; s < e; ++s) {
      const std::size_t lo = s * kSubBatch, hi = std::min(n, lo + kSubBatch);
      const int m = static_cast<int>(hi - lo);
      tau.clear();
      double last_t = 0.0;
      for (int i = 0; i < m; ++i) {
        const QueryPoint& q = points[order[lo + i]];
        xh[i] = static_cast<float>(nz.xHat(q.x_m));
        yh[i] = static_cast<float>(nz.yHat(q.y_m));
        if (i == 0 || q.t_s != last_t) {
          tau.push_back(static_cast<float>(nz.tau(q.t_s)));
          last_t = q.t_s;
        }
        ti[i] = static_cast<int>(tau.size()) - 1;
      }
      Network<float>::Batch batch;
      batch.x_hat = xh.data();
      batch.y_hat = yh.data();
      batch.n = m;
      batch.tau = tau.data();
      batch.n_times = static_cast<int>(tau.size());
      batch.time_index = ti.data();
      if (K == 1) {
        net_.forward(members_[0].data(), batch, ws);
        fn(order.data() + lo, m, ws.out.data());
        continue;
      }
      // A seed ensemble: every member over the same sub-batch, each point's K head outputs side
      // by side (member-major within a point).
      for (int k = 0; k < K; ++k) {
        net_.forward(members_[k].data(), batch, ws);
        for (int i = 0; i < m; ++i)
          std::copy_n(ws.out.data() + i * D, D, joined.data() + (i * K + k) * D);
      }
      fn(order.data() + lo, m, joined.data());
    }
  });
}

void NemoMap::forEachInBounds(
    const std::vector<QueryPoint>& points,
    const std::function<void(std::size_t index, const float* out)>& fn) const {
  const int D = headDim();
  std::size_t n_in = 0;
  for (const auto& q : points) n_in += inBounds(q.x_m, q.y_m) ? 1 : 0;
  if (n_in == points.size()) {  // the usual case: no copy
    forEachSubBatch(points, [&](const std::size_t* idx, int m, const float* o) {
      for (int i = 0; i < m; ++i) fn(idx[i], o + i * D);
    });
    return;
  }
  std::vector<QueryPoint> inside;
  std::vector<std::size_t> where;
  inside.reserve(n_in);
  where.reserve(n_in);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (inBounds(points[i].x_m, points[i].y_m)) {
      inside.push_back(points[i]);
      where.push_back(i);
    }
  forEachSubBatch(inside, [&](const std::size_t* idx, int m, const float* o) {
    for (int i = 0; i < m; ++i) fn(where[idx[i]], o + i * D);
  });
}

std::vector<float> NemoMap::headOutputs(const std::vector<QueryPoint>& points) const {
  const int D = headDim();
  std::vector<float> out(points.size() * D);
  forEachSubBatch(points, [&](const std::size_t* idx, int m, const float* o) {
    for (int i = 0; i < m; ++i) std::copy_n(o + i * D, D, out.data() + idx[i] * D);
  });
  return out;
}

std::optional<double> NemoMap::doIntensity(double x_m, double y_m, double t_s) const {
  if (!model_.coverage) return std::nullopt;
  return model_.coverage->value(model_.normalization, x_m, y_m, t_s);
}

std::optional<Mixture> NemoMap::doQuery(double x_m, double y_m, double t_s) const {
  if (!inBounds(x_m, y_m)) return std::nullopt;
  thread_local Network<float>::Workspace ws;
  const Normalization& nz = model_.normalization;
  const float xh = static_cast<float>(nz.xHat(x_m)), yh = static_cast<float>(nz.yHat(y_m));
  const float tau = static_cast<float>(nz.tau(t_s));
  Network<float>::Batch batch;
  batch.x_hat = &xh;
  batch.y_hat = &yh;
  batch.n = 1;
  batch.tau = &tau;
  batch.n_times = 1;
  if (members_.size() == 1) {
    net_.forward(members_[0].data(), batch, ws);
    return decode(ws.out.data());
  }
  thread_local std::vector<float> joined;
  const int D = net_.outputDim();
  joined.resize(static_cast<std::size_t>(headDim()));
  for (std::size_t k = 0; k < members_.size(); ++k) {
    net_.forward(members_[k].data(), batch, ws);
    std::copy_n(ws.out.data(), D, joined.data() + k * D);
  }
  return decode(joined.data());
}

std::vector<std::optional<Mixture>> NemoMap::doQueryBatch(
    const std::vector<QueryPoint>& points) const {
  std::vector<std::optional<Mixture>> out(points.size());
  forEachInBounds(points, [&](std::size_t k, const float* o) { out[k] = decode(o); });
  return out;
}

std::vector<double> NemoMap::logLikelihoodBatch(const std::vector<QueryPoint>& points,
                                                const std::vector<Velocity>& velocities) const {
  if (points.size() != velocities.size())
    throw InvalidArgument("NemoMap::logLikelihoodBatch: " + std::to_string(points.size()) +
                          " points but " + std::to_string(velocities.size()) + " velocities");
  for (const auto& p : points)
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.t_s))
      throw InvalidArgument("NemoMap::logLikelihoodBatch: query points must be finite");
  for (const auto& v : velocities)
    if (!std::isfinite(v.speed_mps) || !std::isfinite(v.heading_rad))
      throw InvalidArgument("NemoMap::logLikelihoodBatch: velocities must be finite");
  std::vector<double> out(points.size(), -DensityFloors::kMaxNll);
  forEachInBounds(points, [&](std::size_t k, const float* o) {
    const auto mix = decode(o);
    if (mix) out[k] = mix->logPdfFloored(velocities[k].speed_mps, velocities[k].heading_rad);
  });
  return out;
}

std::shared_ptr<NemoMap> loadNemoMap(const std::string& path, int threads) {
  return std::make_shared<NemoMap>(loadModel(path), threads);
}

void registerMapFormats() {
  static std::once_flag once;
  std::call_once(once, [] {
    io::MapFormat f;
    f.name = "nemo";
    f.description = "NeMo neural map model file (lhmp train)";
    f.detect = [](const std::string&, const std::string& head) { return isNemoFileHead(head); };
    f.load = [](const std::string& path, const io::MapLoadOptions&) {
      return std::shared_ptr<const MapOfDynamics>(loadNemoMap(path));
    };
    io::registerMapFormat(std::move(f));
  });
}

}  // namespace lhmp::nemo
