// Statistics of correlated time series: autocorrelation, statistical inefficiency, the
// Flyvbjerg-Petersen blocking error, the end of a start-up transient (MSER, Chodera) and a line
// fit.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <vector>

namespace chute {

// Normalised autocorrelation C(t), t = 0 .. maxLag (fewer for a short series): the covariance
// at lag t averaged over its N - t pairs (as pymbar does), over the variance (divided by N).
// Empty for fewer than two samples or a constant series.
std::vector<double> autocorrelation(std::span<const double> x, std::size_t maxLag);

// Where the sum over C(t) is cut. Past the correlation time the estimated C(t) is noise, and
// summing it only adds variance.
enum class AcfWindow {
  // pymbar.timeseries.statisticalInefficiency: sum up to the first C(t) <= 0 past minLag.
  FirstNegative,
  // Sokal's automatic window: the smallest M with M >= c tau_int(M), tau_int(M) =
  // 1/2 + sum_{t=1..M} C(t) (A. Sokal, Monte Carlo methods in statistical mechanics, 1997).
  Sokal,
};

struct InefficiencyOptions {
  AcfWindow window = AcfWindow::FirstNegative;
  std::size_t minLag = 3; // FirstNegative: lags up to this are summed whatever their sign
  double sokalC = 5.0;    // Sokal: c
  // Also the g of a mean of this many consecutive samples (0: none), from the same C(t) and
  // window: 1 + 2 sum_{t < H} (1 - t/H) C(t), the precision a later average of H samples of the
  // same process will have.
  std::size_t horizon = 0;
};

struct Inefficiency {
  // g = 1 + 2 sum_{t=1}^{M} (1 - t/N) C(t), at least 1: var(mean) = var(x) g / N, and N / g
  // samples are as good as uncorrelated ones. 1 for fewer than two samples or a constant series.
  double g = 1;
  double gHorizon = 1;    // the same for a mean of `horizon` samples (= g without a horizon)
  std::size_t window = 0; // M, the last lag summed
};
Inefficiency statisticalInefficiency(std::span<const double> x, const InefficiencyOptions& o = {});

struct BlockingResult {
  double error = std::numeric_limits<double>::quiet_NaN(); // standard error of the mean
  std::size_t level = 0;     // the level chosen: blocks of 2^level samples
  std::size_t blockSize = 1; // 2^level
  // False when no level with at least minBlocks blocks passed the rule: the series is too short
  // for its correlation time, and the estimate of the highest such level is given.
  bool plateau = false;
  std::vector<double> errors; // the estimate at every level 0, 1, ... (for inspection)
};

// How the blocking level (the plateau) is chosen.
enum class BlockingRule {
  // Lee, Needs, Foulkes & Drummond, Phys. Rev. E 83, 066706 (2011), as pyblock does: the lowest
  // level whose block size B satisfies B^3 > 2 N (e_B / e_0)^4 (e_B the estimate at B), the
  // B that minimises the error of the error: its bias falls as 1/B, its noise grows as sqrt(B/N).
  MinimumError,
  // M. Jonsson, Phys. Rev. E 98, 043304 (2018): the lowest level j at which
  // M_j = sum_{k >= j} n_k gamma_k^2 (n_k blocks at level k, gamma_k their lag-1
  // autocorrelation, bias-corrected) is below the 1 - alpha quantile of chi^2 with as many
  // degrees of freedom as levels summed: no later level's blocks are measurably correlated. It
  // stops early for strong correlation (blocks of a few tau_int, var(mean) some 20% low at
  // rho = 0.9, as the tests show).
  Jonsson,
};

// Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989): average neighbouring pairs again and
// again (an odd last sample is dropped); at each level the naive standard error
// sqrt(c0 / (n (n - 1))) of its n blocks. Once the blocks are longer than the correlation time
// the estimate stops rising, the plateau; `rule` picks its level among those with at least
// minBlocks blocks. NaN error for fewer than four samples.
BlockingResult blockingError(std::span<const double> x,
                             BlockingRule rule = BlockingRule::MinimumError,
                             std::size_t minBlocks = 8, double alpha = 0.01);

// BlockingRule::MinimumError on the estimates errors[j] at levels j = 0, 1, ... (blocks of 2^j
// of `samples` samples, every level with enough blocks to count): the lowest level that meets
// the rule, or none.
std::optional<std::size_t> minimumErrorLevel(std::span<const double> errors, std::size_t samples);

// The 1 - alpha quantile of chi^2 with nu degrees of freedom (for the blocking test).
double chiSquareQuantile(double oneMinusAlpha, double nu);

struct MeanWithError {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN(); // sqrt(s^2 g / N), s^2 over N - 1
  double g = 1;
  double effectiveSamples = 0; // N / g
};
// The mean and its correlation-corrected standard error, by the statistical inefficiency. NaN
// error for fewer than two samples.
MeanWithError meanWithError(std::span<const double> x, const InefficiencyOptions& o = {});

// The standard error of a mean of `horizon` consecutive samples of the stationary series x, with
// the variance and correlation estimated from all of x: sqrt(s^2 gHorizon / horizon). A stretch
// longer than the mean resolves correlations that the mean's own samples cannot (the slow
// wander of a flow's KE). s^2 = sum (x - mean)^2 / (N - g): the sum about the series' own mean
// falls short of N var(x) by var(x) g. NaN for fewer than two samples, or horizon 0 or > N.
double horizonMeanError(std::span<const double> x, std::size_t horizon, InefficiencyOptions o = {});

// The mean of an average's window and its error: the larger of the window's own
// (meanWithError) and horizonMeanError of a mean of the window's length over the steady stretch
// before it (`before`, block means of perBlock samples each) followed by the window in blocks
// of perBlock (its last whole blocks). A flowing pile's KE wanders on times that a 200 tau
// window cannot resolve: its own C(t) falls into its noise first (docs/protocol.md, Averages).
MeanWithError windowMeanWithError(std::span<const double> window, std::span<const double> before,
                                  std::size_t perBlock, const InefficiencyOptions& o = {});

// MSER (White, Simulation 69, 323 (1997)): the truncation d that minimises
// MSER(d) = sum_{i >= d} (x_i - mean_d)^2 / (N - d)^2, the squared standard error of the
// remaining mean were its samples independent: dropping the transient lowers the spread faster
// than it lowers the count. batch > 1 applies it to means of `batch` consecutive samples
// (MSER-5: batch 5, Franklin & White, Proc. Winter Simulation Conf. 2008); the incomplete last
// batch is left out. d is searched over the first maxFraction of the series only (White's rule:
// a minimum in the later part means the run is too short to tell). Returns the index in x
// where the steady part starts (a multiple of batch); 0 for fewer than two batches.
std::size_t msertTruncation(std::span<const double> x, std::size_t batch = 1,
                            double maxFraction = 0.5);

struct Equilibration {
  std::size_t start = 0; // t0: the steady part is x[t0 ..]
  double g = 1;          // statistical inefficiency of x[t0 ..]
  double effectiveSamples = 0;
};
// Chodera, J. Chem. Theory Comput. 12, 1799 (2016), as pymbar.timeseries.detectEquilibration:
// the start t0 that maximises the effective number of uncorrelated samples (N - t0) / g(t0),
// searched over the first maxFraction of the series. O(N^2 window): for short series.
Equilibration detectEquilibration(std::span<const double> x, const InefficiencyOptions& o = {},
                                  double maxFraction = 1.0);

// The least-squares line y = intercept + slope t through (0, y0), (1, y1), ... and its
// residuals. slopeError is the ordinary one, sqrt(s^2 / Sxx), s^2 = sum r^2 / (N - 2), which
// treats the residuals as independent (0 for fewer than three points).
struct LineFit {
  double intercept = 0, slope = 0, slopeError = 0;
  std::vector<double> residuals;
};
LineFit fitLine(std::span<const double> y);

} // namespace chute
