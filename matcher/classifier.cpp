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
                                     const std::vector<int>& labels, double min_sigma) {
  if (values.size() != labels.size())
    throw std::invalid_argument("fitGaussianTwoClass: one label per value");
  GaussianTwoClass g;
  double sum[2] = {0.0, 0.0}, sq[2] = {0.0, 0.0};
  int n[2] = {0, 0};
  for (std::size_t k = 0; k < values.size(); ++k) {
    const int c = labels[k] ? 1 : 0;
    sum[c] += values[k];
    ++n[c];
  }
  const double mean[2] = {n[0] ? sum[0] / n[0] : 0.0, n[1] ? sum[1] / n[1] : 0.0};
  for (std::size_t k = 0; k < values.size(); ++k) {
    const int c = labels[k] ? 1 : 0;
    sq[c] += (values[k] - mean[c]) * (values[k] - mean[c]);
  }
  auto sd = [&](int c) { return std::max(min_sigma, n[c] > 0 ? std::sqrt(sq[c] / n[c]) : 0.0); };
  g.mu_pos = mean[1];
  g.sigma_pos = sd(1);
  g.n_pos = n[1];
  g.mu_neg = mean[0];
  g.sigma_neg = sd(0);
  g.n_neg = n[0];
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
                              const LogisticSettings& settings) {
  ClassifierFit out;
  const Eigen::Index n = errors.rows(), m = errors.cols();
  for (Eigen::Index k = 0; k < m; ++k) {
    std::vector<double> column(errors.col(k).data(), errors.col(k).data() + n);
    out.classifier.phi.push_back(fitGaussianTwoClass(column, labels));
  }
  Eigen::MatrixXd features(n, m);
  for (Eigen::Index i = 0; i < n; ++i)
    features.row(i) = out.classifier.features(errors.row(i).transpose()).transpose();
  out.fit = fitLogistic(features, labels, settings);
  out.classifier.logistic = out.fit.model;
  return out;
}

}  // namespace mineloop::matcher
