#include "matcher/classifier.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mineloop::matcher {
namespace {

double logNormal(double e, double mu, double sigma) {
  const double z = (e - mu) / sigma;
  return -0.5 * z * z - std::log(sigma) - 0.5 * std::log(2.0 * std::numbers::pi);
}

/// 1 / Phi^-1(3/4): the MAD of normal data times this is its standard deviation.
constexpr double kMadToSigma = 1.482602218505602;

/// The median of `v` (reordered; the mean of the two middle values for an even count).
double median(std::vector<double>& v) {
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

double sigmoid(double z) {
  return z >= 0.0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

}  // namespace

double GaussianTwoClass::phi(double e) const {
  if (n_pos == 0) return 0.0;
  if (n_neg == 0) return 1.0;
  // N+ / (N+ + N-) = 1 / (1 + exp(log N- - log N+)), without 0 / 0 far in the tails.
  return sigmoid(logNormal(e, mu_pos, sigma_pos) - logNormal(e, mu_neg, sigma_neg));
}

GaussianTwoClass fitGaussianTwoClass(const std::vector<double>& values,
                                     const std::vector<int>& labels, GaussianFit fit,
                                     double min_sigma) {
  if (values.size() != labels.size())
    throw std::invalid_argument("fitGaussianTwoClass: one label per value");
  std::vector<double> by_class[2];
  for (std::size_t k = 0; k < values.size(); ++k) by_class[labels[k] ? 1 : 0].push_back(values[k]);
  double centre[2] = {0.0, 0.0}, spread[2] = {0.0, 0.0};
  for (int c = 0; c < 2; ++c) {
    std::vector<double>& v = by_class[c];
    if (v.empty()) continue;
    const double n = static_cast<double>(v.size());
    double sum = 0.0, sq = 0.0;
    for (double x : v) sum += x;
    const double mean = sum / n;
    for (double x : v) sq += (x - mean) * (x - mean);
    centre[c] = mean;
    spread[c] = std::sqrt(sq / n);
    if (fit == GaussianFit::kRobust) {
      const double med = median(v);
      for (double& x : v) x = std::abs(x - med);
      const double mad = median(v);
      centre[c] = med;
      if (mad > 0.0) spread[c] = kMadToSigma * mad;
    }
  }
  GaussianTwoClass g;
  g.mu_pos = centre[1];
  g.sigma_pos = std::max(min_sigma, spread[1]);
  g.n_pos = static_cast<int>(by_class[1].size());
  g.mu_neg = centre[0];
  g.sigma_neg = std::max(min_sigma, spread[0]);
  g.n_neg = static_cast<int>(by_class[0].size());
  return g;
}

double LogisticModel::probability(const Eigen::VectorXd& x) const {
  if (w.size() != x.size() + 1) throw std::invalid_argument("LogisticModel: feature count");
  return sigmoid(w(0) + w.tail(x.size()).dot(x));
}

LogisticFit fitLogistic(const Eigen::MatrixXd& x, const std::vector<int>& y,
                        const LogisticSettings& s) {
  if (static_cast<std::size_t>(x.rows()) != y.size())
    throw std::invalid_argument("fitLogistic: one label per row");
  const Eigen::Index n = x.rows(), m = x.cols() + 1;
  Eigen::MatrixXd X(n, m);
  X.col(0).setOnes();
  X.rightCols(x.cols()) = x;
  Eigen::VectorXd weight(n), target(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    target(i) = y[i] ? 1.0 : 0.0;
    weight(i) = y[i] ? s.positive_weight : 1.0;
  }
  Eigen::VectorXd penalty = Eigen::VectorXd::Constant(m, s.ridge);
  penalty(0) = 0.0;
  auto objective = [&](const Eigen::VectorXd& w) {  // weighted log-likelihood minus penalty
    double ll = 0.0;
    const Eigen::VectorXd z = X * w;
    for (Eigen::Index i = 0; i < n; ++i) {
      // log sigma(z) and log(1 - sigma(z)), stable for large |z|.
      const double log_p = -std::log1p(std::exp(-std::abs(z(i)))) + std::min(z(i), 0.0);
      const double log_q = log_p - z(i);
      ll += weight(i) * (target(i) * log_p + (1.0 - target(i)) * log_q);
    }
    return ll - 0.5 * (penalty.array() * w.array().square()).sum();
  };
  LogisticFit fit;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m);
  double current = objective(w);
  for (int it = 0; it < s.max_iterations; ++it) {
    const Eigen::VectorXd z = X * w;
    Eigen::VectorXd p(n), h(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      p(i) = sigmoid(z(i));
      h(i) = weight(i) * p(i) * (1.0 - p(i));
    }
    const Eigen::VectorXd gradient =
        X.transpose() * (weight.array() * (target - p).array()).matrix() -
        (penalty.array() * w.array()).matrix();
    Eigen::MatrixXd H = X.transpose() * h.asDiagonal() * X;
    H.diagonal() += penalty + Eigen::VectorXd::Constant(m, 1e-12);
    const Eigen::VectorXd step = H.ldlt().solve(gradient);
    if (!step.allFinite()) break;
    // Newton step, halved until the objective does not fall.
    double t = 1.0, next = objective(w + step);
    while (next < current && t > 1e-8) {
      t *= 0.5;
      next = objective(w + t * step);
    }
    w += t * step;
    current = next;
    fit.iterations = it + 1;
    if ((t * step).norm() < s.tolerance) {
      fit.converged = true;
      break;
    }
  }
  fit.model.w = w;
  fit.log_likelihood = current + 0.5 * (penalty.array() * w.array().square()).sum();
  return fit;
}

Eigen::VectorXd NodeClassifier::features(const Eigen::VectorXd& errors) const {
  if (static_cast<std::size_t>(errors.size()) != phi.size())
    throw std::invalid_argument("NodeClassifier: error vector length");
  Eigen::VectorXd f(errors.size());
  for (Eigen::Index k = 0; k < errors.size(); ++k) f(k) = phi[k].phi(errors(k));
  return f;
}

double NodeClassifier::probability(const Eigen::VectorXd& errors) const {
  return logistic.probability(features(errors));
}

ClassifierFit trainClassifier(const Eigen::MatrixXd& errors, const std::vector<int>& labels,
                              const LogisticSettings& settings, GaussianFit phi_fit) {
  ClassifierFit out;
  const Eigen::Index n = errors.rows(), m = errors.cols();
  for (Eigen::Index k = 0; k < m; ++k) {
    std::vector<double> column(errors.col(k).data(), errors.col(k).data() + n);
    out.classifier.phi.push_back(fitGaussianTwoClass(column, labels, phi_fit));
  }
  Eigen::MatrixXd features(n, m);
  for (Eigen::Index i = 0; i < n; ++i)
    features.row(i) = out.classifier.features(errors.row(i).transpose()).transpose();
  out.fit = fitLogistic(features, labels, settings);
  out.classifier.logistic = out.fit.model;
  return out;
}

}  // namespace mineloop::matcher
