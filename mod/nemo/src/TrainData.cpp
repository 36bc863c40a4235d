// The trainer's data (Trainer.hpp): normalised rows, the train/validation split (by person, by row
// or by time block) and the two passes over a sample source that give every rank its rows.

#include <algorithm>
#include <cmath>

#include "TrainDetail.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::nemo {

bool isValidationBlock(double t_s, double block_s, int modulus) {
  std::int64_t r = static_cast<std::int64_t>(std::floor(t_s / block_s)) % modulus;
  if (r < 0) r += modulus;
  return r == modulus - 1;
}

void shuffleIndices(std::vector<std::size_t>& v, std::uint64_t seed_a, std::uint64_t seed_b) {
  auto rng = detail::seededRng(seed_a, seed_b, 0x5fu);
  detail::shuffleWith(v, rng);
}

TrainingRows prepareRows(const std::vector<VelocitySample>& samples, Normalization& nz) {
  if (nz.time_mode == TimeMode::kLinear && !samples.empty()) {
    double lo = samples.front().t_s, hi = lo;
    for (const auto& s : samples) {
      lo = std::min(lo, s.t_s);
      hi = std::max(hi, s.t_s);
    }
    if (!(hi > lo))
      throw InvalidArgument("linear time mode: the training data spans no time (t_min = t_max = " +
                            std::to_string(lo) + ")");
    nz.t_min = lo;
    nz.t_max = hi;
  }
  nz.validate();
  TrainingRows r;
  const std::size_t n = samples.size();
  r.x_hat.resize(n);
  r.y_hat.resize(n);
  r.tau.resize(n);
  r.speed.resize(n);
  r.heading.resize(n);
  r.person.resize(n);
  r.t_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& s = samples[i];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.t_s) ||
        !std::isfinite(s.speed_mps) || !std::isfinite(s.heading_rad))
      throw InvalidArgument("training sample " + std::to_string(i) + " is not finite");
    r.x_hat[i] = static_cast<float>(nz.xHat(s.x_m));
    r.y_hat[i] = static_cast<float>(nz.yHat(s.y_m));
    r.tau[i] = static_cast<float>(nz.tau(s.t_s));
    r.speed[i] = static_cast<float>(s.speed_mps);
    r.heading[i] = static_cast<float>(wrapTo2Pi(s.heading_rad));
    r.person[i] = s.person_id;
    r.t_s[i] = s.t_s;
  }
  return r;
}

namespace detail {

SampleCount countSamples(const SampleSource& source, const TrainOptions& opt) {
  SampleCount c;
  std::size_t& n = c.n;
  source([&](const VelocitySample* s, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i, ++n) {
      const VelocitySample& v = s[i];
      if (!std::isfinite(v.x_m) || !std::isfinite(v.y_m) || !std::isfinite(v.t_s) ||
          !std::isfinite(v.speed_mps) || !std::isfinite(v.heading_rad))
        throw InvalidArgument("training sample " + std::to_string(n) + " is not finite");
      if (n == 0) c.t_lo = c.t_hi = v.t_s;
      c.t_lo = std::min(c.t_lo, v.t_s);
      c.t_hi = std::max(c.t_hi, v.t_s);
      if (opt.split == SplitMode::kPerson) ++c.person_count[v.person_id];
      if (opt.split == SplitMode::kTimeBlocks &&
          isValidationBlock(v.t_s, opt.block_s, opt.block_modulus))
        ++c.n_val_blocks;
    }
  });
  if (n == 0) throw InvalidArgument("train: no training samples");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw InvalidArgument("train: " + std::to_string(n) +
                          " samples; at most 4294967295 in one run (32-bit row indices)");
  return c;
}

TrainData splitAndLoad(const SampleSource& source, const TrainOptions& opt, const Normalization& nz,
                       SampleCount& count, const Communicator* comm, std::size_t R,
                       std::size_t rank, TrainResult& result) {
  TrainData d;
  const std::size_t n = count.n;
  d.n = n;
  // Split: which samples are validation (the same sets as ever: the person shuffle, the row
  // shuffle and the blocks are unchanged), decided before the rows are made.
  std::size_t n_val = 0;
  std::vector<std::int64_t> val_persons;
  std::vector<std::uint8_t> val_mask;  // row split: 1 byte per sample
  if (opt.split == SplitMode::kPerson) {
    auto& person_count = count.person_count;
    std::vector<std::int64_t> persons;
    persons.reserve(person_count.size());
    for (const auto& pc : person_count) persons.push_back(pc.first);
    std::sort(persons.begin(), persons.end());
    std::vector<std::size_t> order(persons.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rng = seededRng(opt.seed, 0, 0x59u);
    shuffleWith(order, rng);
    std::size_t n_val_p =
        static_cast<std::size_t>(std::llround(opt.validation_fraction * persons.size()));
    if (opt.validation_fraction > 0 && n_val_p == 0 && persons.size() >= 2) n_val_p = 1;
    for (std::size_t i = 0; i < n_val_p; ++i) val_persons.push_back(persons[order[i]]);
    std::sort(val_persons.begin(), val_persons.end());
    for (const auto id : val_persons) n_val += person_count[id];
    result.validation_persons = n_val_p;
    result.train_persons = persons.size() - n_val_p;
  } else if (opt.split == SplitMode::kTimeBlocks) {
    n_val = count.n_val_blocks;
    // Else the training NLL would be reported (and chosen on) as the validation NLL.
    if (n_val == 0 && n > 0)
      throw InvalidArgument(
          "training.split = time_blocks: no sample falls in a validation block (training.block_s "
          "= " +
          formatNumber(opt.block_s) +
          " s, training.block_modulus = " + std::to_string(opt.block_modulus) +
          ", data from t = " + formatNumber(count.t_lo) + " to " + formatNumber(count.t_hi) +
          " s); choose a block_s and block_modulus whose "
          "validation blocks the data reaches");
  } else {
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    auto rng = seededRng(opt.seed, 0, 0x59u);
    shuffleWith(order, rng);
    n_val = static_cast<std::size_t>(std::llround(opt.validation_fraction * n));
    val_mask.assign(n, 0);
    for (std::size_t k = 0; k < n_val; ++k) val_mask[order[k]] = 1;
  }
  count.person_count = {};
  const std::size_t n_train = n - n_val;
  if (n_train == 0) throw InvalidArgument("train: the split left no training samples");
  result.train_samples = n_train;
  result.validation_samples = n_val;
  d.n_train = n_train;
  d.n_val = n_val;

  // Pass 2: the rows of this rank (training row j and validation row v in sample order; rank r
  // holds those with j mod ranks = r) and the data fingerprint of all of them.
  CompactRows& train_rows = d.train_rows;
  CompactRows& val_rows = d.val_rows;
  train_rows.reserve((n_train + R - 1 - rank) / R);
  val_rows.reserve((n_val + R - 1 - rank) / R);
  std::uint64_t& data_fp = d.fingerprint;
  {
    std::size_t i = 0, j = 0, v = 0;
    source([&](const VelocitySample* s, std::size_t k) {
      for (std::size_t q = 0; q < k; ++q, ++i) {
        const VelocitySample& smp = s[q];
        const float row[5] = {
            static_cast<float>(nz.xHat(smp.x_m)), static_cast<float>(nz.yHat(smp.y_m)),
            static_cast<float>(nz.tau(smp.t_s)), static_cast<float>(smp.speed_mps),
            static_cast<float>(wrapTo2Pi(smp.heading_rad))};
        data_fp = fnv(data_fp, row, sizeof row);
        data_fp = fnv(data_fp, &smp.person_id, sizeof smp.person_id);
        bool val = false;
        if (opt.split == SplitMode::kPerson)
          val = std::binary_search(val_persons.begin(), val_persons.end(), smp.person_id);
        else if (opt.split == SplitMode::kTimeBlocks)
          val = isValidationBlock(smp.t_s, opt.block_s, opt.block_modulus);
        else
          val = val_mask[i] != 0;
        const std::size_t pos = val ? v++ : j++;
        if (pos % R == rank)
          (val ? val_rows : train_rows).push(row[0], row[1], row[2], row[3], row[4]);
      }
    });
    if (i != n || j != n_train || v != n_val)
      throw InvalidArgument("train: the sample source gave " + std::to_string(i) +
                            " samples on its second pass, " + std::to_string(n) +
                            " on its first (it must give the same samples every time)");
  }
  // Who holds what: every rank's training rows (a collective: every rank sums its own count into
  // its slot), so a run that came up as one-rank jobs shows it.
  {
    std::vector<double> shard(R, 0.0);
    shard[rank] = static_cast<double>(train_rows.size());
    if (comm) comm->sum_doubles(shard.data(), R);
    result.rank_train_samples.assign(R, 0);
    for (std::size_t r = 0; r < R; ++r)
      result.rank_train_samples[r] = static_cast<std::size_t>(std::llround(shard[r]));
  }
  d.split_bytes = val_mask.capacity();
  return d;
}

}  // namespace detail
}  // namespace lhmp::nemo
