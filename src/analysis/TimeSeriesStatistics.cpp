// Autocorrelation, statistical inefficiency, blocking, MSER and Chodera's equilibration detection.
#include "analysis/TimeSeriesStatistics.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace chute {

namespace {

double meanOf(std::span<const double> x) {
  double m = 0;
  for (double v : x)
    m += v;
  return x.empty() ? 0.0 : m / static_cast<double>(x.size());
}

// C(t) about the given mean and variance: the lag-t covariance averaged over its N - t pairs.
double lagCorrelation(std::span<const double> x, double mean, double var, std::size_t t) {
  const std::size_t n = x.size();
  double c = 0;
  for (std::size_t i = 0; i + t < n; ++i)
    c += (x[i] - mean) * (x[i + t] - mean);
  return c / static_cast<double>(n - t) / var;
}

// Regularised lower incomplete gamma P(a, x), by its series (converges for every x, fast for the
// small a and x of the blocking test) or, past x > a + 1, by the continued fraction for Q.
double regularisedGammaP(double a, double x) {
  if (x <= 0)
    return 0;
  const double logPrefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int k = 1; k < 1000 && term > sum * 1e-16; ++k) {
      term *= x / (a + k);
      sum += term;
    }
    return sum * std::exp(logPrefix);
  }
  // Lentz's method for the continued fraction of Q(a, x) (Numerical Recipes, gcf).
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < tiny)
      d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny)
      c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-16)
      break;
  }
  return 1 - std::exp(logPrefix) * h;
}

} // namespace

std::vector<double> autocorrelation(std::span<const double> x, std::size_t maxLag) {
  const std::size_t n = x.size();
  if (n < 2)
    return {};
  const double m = meanOf(x);
  double var = 0;
  for (double v : x)
    var += (v - m) * (v - m) / static_cast<double>(n);
  if (!(var > 0))
    return {};
  std::vector<double> c;
  for (std::size_t t = 0; t <= std::min(maxLag, n - 1); ++t)
    c.push_back(lagCorrelation(x, m, var, t));
  return c;
}

// C(t) is computed lag by lag, only as far as the window needs: the window is a few correlation
// times, so the cost is N times that, not N^2.
Inefficiency statisticalInefficiency(std::span<const double> x, const InefficiencyOptions& o) {
  Inefficiency r;
  const std::size_t n = x.size();
  if (n < 2)
    return r;
  const double m = meanOf(x);
  double var = 0;
  for (double v : x)
    var += (v - m) * (v - m) / static_cast<double>(n);
  if (!(var > 0))
    return r;
  const double nd = static_cast<double>(n), hd = static_cast<double>(o.horizon);
  double g = 1, gh = 1, tauInt = 0.5; // tauInt: Sokal's, unweighted, for the window
  std::size_t window = 0;
  // Lags up to N - 2: the last one would rest on a single pair.
  for (std::size_t t = 1; t + 2 <= n; ++t) {
    const double c = lagCorrelation(x, m, var, t);
    if (o.window == AcfWindow::FirstNegative && c <= 0 && t > o.minLag)
      break;
    const double td = static_cast<double>(t);
    g += 2 * c * (1 - td / nd);
    if (t < o.horizon)
      gh += 2 * c * (1 - td / hd);
    tauInt += c;
    window = t;
    if (o.window == AcfWindow::Sokal && td >= o.sokalC * tauInt)
      break;
  }
  // An anticorrelated estimate is taken as uncorrelated, as pymbar does.
  r.g = std::max(1.0, g);
  r.gHorizon = o.horizon > 0 ? std::max(1.0, gh) : r.g;
  r.window = window;
  return r;
}

std::optional<std::size_t> minimumErrorLevel(std::span<const double> errors, std::size_t samples) {
  if (errors.empty())
    return std::nullopt;
  const double e0 = errors[0];
  for (std::size_t j = 0; j < errors.size(); ++j) {
    const double bsize = std::ldexp(1.0, static_cast<int>(j));
    const double ratio = e0 > 0 ? errors[j] / e0 : 1.0;
    if (bsize * bsize * bsize > 2 * static_cast<double>(samples) * std::pow(ratio, 4))
      return j;
  }
  return std::nullopt;
}

double chiSquareQuantile(double p, double nu) {
  // Bisection on P(nu/2, x/2) = p: monotone, and the quantile lies below nu + 20 sqrt(2 nu) + 40.
  double lo = 0, hi = nu + 20 * std::sqrt(2 * nu) + 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (regularisedGammaP(0.5 * nu, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

BlockingResult blockingError(std::span<const double> x, BlockingRule rule, std::size_t minBlocks,
                             double alpha) {
  BlockingResult r;
  const std::size_t n0 = x.size();
  if (n0 < 4)
    return r;
  std::vector<double> b(x.begin(), x.end());
  std::vector<double> terms;   // Jonsson: n_k (gamma_k + (n_k - 1) / n_k^2)^2 at each level
  std::vector<std::size_t> ns; // blocks at each level
  while (b.size() >= 2) {
    const std::size_t n = b.size();
    const double nd = static_cast<double>(n);
    const double m = meanOf(b);
    double c0 = 0, c1 = 0;
    for (std::size_t i = 0; i < n; ++i)
      c0 += (b[i] - m) * (b[i] - m);
    for (std::size_t i = 0; i + 1 < n; ++i)
      c1 += (b[i] - m) * (b[i + 1] - m);
    r.errors.push_back(std::sqrt(c0 / nd / (nd - 1)));
    ns.push_back(n);
    // For independent blocks the lag-1 autocorrelation estimated about the sample mean is
    // -(n - 1) / n^2 on average: Jonsson's correction.
    const double rho1 = c0 > 0 ? c1 / c0 : 0.0;
    const double dev = rho1 + (nd - 1) / (nd * nd);
    terms.push_back(nd * dev * dev);
    std::vector<double> next(n / 2);
    for (std::size_t i = 0; i < n / 2; ++i)
      next[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
    b = std::move(next);
  }
  // The levels with enough blocks for an estimate (level 0 always counts).
  std::size_t usable = 1;
  while (usable < ns.size() && ns[usable] >= std::max<std::size_t>(minBlocks, 2))
    ++usable;
  std::size_t chosen = usable - 1;
  if (rule == BlockingRule::MinimumError) {
    const std::optional<std::size_t> j =
        minimumErrorLevel(std::span<const double>(r.errors).first(usable), n0);
    r.plateau = j.has_value();
    chosen = j.value_or(chosen);
  } else {
    std::vector<double> tail(terms.size());
    double sum = 0;
    for (std::size_t k = terms.size(); k-- > 0;)
      tail[k] = sum += terms[k];
    for (std::size_t j = 0; j < usable; ++j)
      if (tail[j] < chiSquareQuantile(1 - alpha, static_cast<double>(terms.size() - j))) {
        chosen = j;
        r.plateau = true;
        break;
      }
  }
  r.level = chosen;
  r.blockSize = std::size_t{1} << chosen;
  r.error = r.errors[chosen];
  return r;
}

double horizonMeanError(std::span<const double> x, std::size_t horizon, InefficiencyOptions o) {
  const std::size_t n = x.size();
  if (n < 2 || horizon == 0 || horizon > n)
    return std::numeric_limits<double>::quiet_NaN();
  o.horizon = horizon;
  const Inefficiency ineff = statisticalInefficiency(x, o);
  const double m = meanOf(x);
  double ss = 0;
  for (double v : x)
    ss += (v - m) * (v - m);
  // At least one degree of freedom: a g near N leaves the variance barely determined.
  const double dof = std::max(1.0, static_cast<double>(n) - ineff.g);
  return std::sqrt(ss / dof * ineff.gHorizon / static_cast<double>(horizon));
}

MeanWithError meanWithError(std::span<const double> x, const InefficiencyOptions& o) {
  MeanWithError r;
  const std::size_t n = x.size();
  if (n == 0)
    return r;
  r.mean = meanOf(x);
  r.effectiveSamples = static_cast<double>(n);
  if (n < 2)
    return r;
  double ss = 0;
  for (double v : x)
    ss += (v - r.mean) * (v - r.mean);
  r.g = statisticalInefficiency(x, o).g;
  r.error = std::sqrt(ss / static_cast<double>(n - 1) * r.g / static_cast<double>(n));
  r.effectiveSamples = static_cast<double>(n) / r.g;
  return r;
}

MeanWithError windowMeanWithError(std::span<const double> window, std::span<const double> before,
                                  std::size_t perBlock, const InefficiencyOptions& o) {
  MeanWithError r = meanWithError(window, o);
  const std::size_t blocks = perBlock > 0 ? window.size() / perBlock : 0;
  if (blocks == 0)
    return r;
  std::vector<double> stretch(before.begin(), before.end());
  // The last whole blocks: the stretch's blocks end where the window begins, a short first
  // block would not be one of them.
  const std::size_t skip = window.size() - blocks * perBlock;
  for (std::size_t b = 0; b < blocks; ++b) {
    double sum = 0;
    for (std::size_t k = 0; k < perBlock; ++k)
      sum += window[skip + b * perBlock + k];
    stretch.push_back(sum / static_cast<double>(perBlock));
  }
  const double wide = horizonMeanError(stretch, blocks, o);
  if (wide > r.error) {
    r.error = wide;
    // The g that gives this error from the window's own variance.
    double ss = 0;
    for (double v : window)
      ss += (v - r.mean) * (v - r.mean);
    const double n = static_cast<double>(window.size());
    // A constant window has no such g: the stretch's spread is all there is.
    r.g = ss > 0 ? wide * wide * n * (n - 1) / ss : std::numeric_limits<double>::infinity();
    r.effectiveSamples = n / r.g;
  }
  return r;
}

// Suffix sums make each MSER(d) O(1). The series is centred first: phi's spread is 1e-3 of its
// value, and uncentred sums of squares would cancel its digits.
std::size_t msertTruncation(std::span<const double> x, std::size_t batch, double maxFraction) {
  batch = std::max<std::size_t>(1, batch);
  const std::size_t nb = x.size() / batch;
  if (nb < 2)
    return 0;
  std::vector<double> y(nb);
  const double ref = meanOf(x);
  for (std::size_t i = 0; i < nb; ++i) {
    double s = 0;
    for (std::size_t k = 0; k < batch; ++k)
      s += x[i * batch + k] - ref;
    y[i] = s / static_cast<double>(batch);
  }
  // d from 0 to the last one within maxFraction, keeping at least two batches.
  const auto dMax = std::min<std::size_t>(
      nb - 2, static_cast<std::size_t>(std::floor(maxFraction * static_cast<double>(nb))));
  double s1 = 0, s2 = 0;
  std::vector<double> mser(nb);
  for (std::size_t i = nb; i-- > 0;) {
    s1 += y[i];
    s2 += y[i] * y[i];
    const double k = static_cast<double>(nb - i);
    mser[i] = std::max(0.0, s2 - s1 * s1 / k) / (k * k);
  }
  std::size_t best = 0;
  for (std::size_t d = 1; d <= dMax; ++d)
    if (mser[d] < mser[best])
      best = d;
  return best * batch;
}

Equilibration detectEquilibration(std::span<const double> x, const InefficiencyOptions& o,
                                  double maxFraction) {
  Equilibration best;
  const std::size_t n = x.size();
  if (n < 3)
    return best;
  const auto tMax = std::min<std::size_t>(
      n - 2, static_cast<std::size_t>(std::floor(maxFraction * static_cast<double>(n))));
  for (std::size_t t = 0; t <= tMax; ++t) {
    const double g = statisticalInefficiency(x.subspan(t), o).g;
    const double neff = static_cast<double>(n - t) / g;
    if (t == 0 || neff > best.effectiveSamples)
      best = {t, g, neff};
  }
  return best;
}

LineFit fitLine(std::span<const double> y) {
  LineFit f;
  const std::size_t n = y.size();
  if (n == 0)
    return f;
  const double nd = static_cast<double>(n);
  // Each sample divided before it is summed, as the protocol's trend test has always summed.
  double yMean = 0;
  for (double v : y)
    yMean += v / nd;
  f.intercept = yMean;
  f.residuals.assign(n, 0.0);
  if (n < 2) {
    return f;
  }
  // Centred sums: the normal equations without their cancellation.
  const double xMean = 0.5 * (nd - 1);
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = static_cast<double>(k) - xMean;
    sxx += dx * dx;
    sxy += dx * (y[k] - yMean);
  }
  f.slope = sxy / sxx;
  f.intercept = yMean - f.slope * xMean;
  double ss = 0;
  for (std::size_t k = 0; k < n; ++k) {
    f.residuals[k] = y[k] - yMean - f.slope * (static_cast<double>(k) - xMean);
    ss += f.residuals[k] * f.residuals[k];
  }
  if (n > 2)
    f.slopeError = std::sqrt(ss / (nd - 2) / sxx);
  return f;
}

} // namespace chute
