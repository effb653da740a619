#pragma once
/// The paper's classifier (Sec. 3.4, eqs. 2-4), one per node degree: each element of the error
/// vector goes through a Gaussian two-class classifier Phi_i, and logistic regression on the
/// Phi_i, fitted by maximum likelihood with correct matches weighted more, gives P(match).
#include <Eigen/Core>
#include <vector>

namespace mineloop::matcher {

/// How each class's Gaussian is estimated from its training values.
enum class GaussianFit {
  kMoments,  ///< mean and standard deviation (the paper's)
  /// median and 1.4826 x the median absolute deviation (the standard deviation for normal
  /// data): a few far-off values (a correct match whose detection or alignment failed) barely
  /// move it, where they widen the moments' Gaussian without bound
  kRobust,
};

/// Phi(e) = N(e; mu+, sigma+) / (N(e; mu+, sigma+) + N(e; mu-, sigma-)) (eq. 4).
struct GaussianTwoClass {
  double mu_pos = 0.0, sigma_pos = 1.0;
  double mu_neg = 0.0, sigma_neg = 1.0;
  int n_pos = 0, n_neg = 0;  ///< training samples per class (0: the class is absent)
  double phi(double e) const;
};

/// Centre and spread per class by `fit`; a class's sigma is at least `min_sigma` (a constant
/// element would otherwise make a zero-width Gaussian). kRobust falls back to the standard
/// deviation when more than half of a class's values are equal (a zero MAD).
GaussianTwoClass fitGaussianTwoClass(const std::vector<double>& values,
                                     const std::vector<int>& labels,
                                     GaussianFit fit = GaussianFit::kMoments,
                                     double min_sigma = 1e-9);

struct LogisticSettings {
  double positive_weight = 2.0;  ///< correct matches count this many times (Sec. 4.5)
  double ridge = 1e-6;           ///< L2 penalty on w_1..w_n: keeps the weights finite when the
                                 ///< training set is separable (maximum likelihood diverges there)
  int max_iterations = 100;
  double tolerance = 1e-10;  ///< Newton step norm at convergence
};

/// P = 1 / (1 + exp(-(w0 + sum w_i x_i))) (eqs. 2-3).
struct LogisticModel {
  Eigen::VectorXd w;  ///< w0 (intercept), then one weight per feature
  double probability(const Eigen::VectorXd& x) const;
};

struct LogisticFit {
  LogisticModel model;
  bool converged = false;
  int iterations = 0;
  double log_likelihood = 0.0;  ///< weighted
};

/// Weighted maximum likelihood by Newton's method (iteratively reweighted least squares).
/// Rows of `x` are samples; `y` is 1 for a correct match, 0 otherwise.
LogisticFit fitLogistic(const Eigen::MatrixXd& x, const std::vector<int>& y,
                        const LogisticSettings& settings = {});

/// Phi per error-vector element, then logistic regression on the Phi values.
struct NodeClassifier {
  std::vector<GaussianTwoClass> phi;
  LogisticModel logistic;
  Eigen::VectorXd features(const Eigen::VectorXd& errors) const;  ///< Phi_i(e_i)
  double probability(const Eigen::VectorXd& errors) const;
};

struct ClassifierFit {
  NodeClassifier classifier;
  LogisticFit fit;
};

/// Rows of `errors` are error vectors; `labels` 1 for correct matches.
ClassifierFit trainClassifier(const Eigen::MatrixXd& errors, const std::vector<int>& labels,
                              const LogisticSettings& settings = {},
                              GaussianFit phi_fit = GaussianFit::kMoments);

}  // namespace mineloop::matcher
