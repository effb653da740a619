#include "matcher/training.hpp"

#include "matcher/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace mineloop::matcher {
namespace {

struct Candidate {
  std::size_t set, i, j;
  bool correct;
  double radius_diff;
  Alignment2d a2;
  Alignment3d a3;
};

/// The q-quantile of the values (q = 1: the largest), by the nearest rank.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * v.size()));
  return v[std::max<std::size_t>(k, 1) - 1];
}

/// One degree's thresholds learnt from the training sets a fold uses (Sec. 4.2-4.3).
struct Fold {
  std::vector<char> uses;  ///< per training set
  bool ok = false;         ///< the sets hold a correct match of the degree
  double radius_threshold = 0.0, mse2d_threshold = 0.0;
};

bool withinRadius(const Candidate& c, const Fold& f) {
  return f.uses[c.set] && c.radius_diff <= f.radius_threshold;
}

bool reachesClassifier(const Candidate& c, const Fold& f) {
  return c.radius_diff <= f.radius_threshold && c.a2.ok && c.a2.icp.mse <= f.mse2d_threshold &&
         c.a3.ok;
}

Eigen::Matrix<double, kErrorElements, 1> errorVector(const Candidate& c) {
  Eigen::Matrix<double, kErrorElements, 1> e;
  e << c.radius_diff, c.a2.icp.mse, c.a3.icp.mse, c.a3.normal_angle;
  return e;
}

}  // namespace

double cheapestThreshold(std::vector<std::pair<double, bool>> scored, double cost, double floor) {
  std::sort(scored.begin(), scored.end());
  // Walking t up through the scores: t = scored[k].first misses the correct pairs below k.
  double missed = 0.0, kept_incorrect = 0.0;
  for (const auto& [p, correct] : scored)
    if (p >= floor && !correct) kept_incorrect += 1.0;
  for (const auto& [p, correct] : scored)
    if (p < floor && correct) missed += 1.0;
  double best_t = floor, best = cost * missed + kept_incorrect;
  for (std::size_t k = 0; k < scored.size(); ++k) {
    const auto& [p, correct] = scored[k];
    if (p < floor) continue;
    // Scores equal to p stay in at t = p; everything below is out.
    if (k == 0 || scored[k - 1].first < p) {
      const double c = cost * missed + kept_incorrect;
      if (c < best) {
        best = c;
        best_t = p;
      }
    }
    if (correct) {
      missed += 1.0;
    } else {
      kept_incorrect -= 1.0;
    }
  }
  return best_t;
}

TrainingResult train(const std::vector<LabelledSet>& sets, const MatchSettings& match,
                     const TrainingSettings& s) {
  TrainingResult out;
  std::set<int> degrees;
  for (const LabelledSet& set : sets)
    for (const PreparedNode& n : set.nodes) degrees.insert(n.degree);
  const bool cv = s.cv_missed_cost > 0.0 && sets.size() >= 2;
  for (int d : degrees) {
    DegreeTrainingReport rep;
    rep.degree = d;
    std::vector<Candidate> all;
    for (std::size_t si = 0; si < sets.size(); ++si) {
      const LabelledSet& set = sets[si];
      for (std::size_t i = 0; i < set.nodes.size(); ++i) {
        for (std::size_t j = 0; j < set.nodes.size(); ++j) {
          if (i == j || set.nodes[i].degree != d || set.nodes[j].degree != d) continue;
          const bool correct = set.correct.at(i).at(j) != 0;
          all.push_back(
              {si, i, j, correct, std::abs(set.nodes[i].radius - set.nodes[j].radius), {}, {}});
        }
      }
    }
    rep.pairs = static_cast<int>(all.size());
    // Fold 0 trains on every set (the model); with cross-validation, fold k + 1 leaves set k
    // out. A fold's thresholds never need a pair aligned beyond the largest of them.
    std::vector<Fold> folds(cv ? sets.size() + 1 : 1);
    for (std::size_t f = 0; f < folds.size(); ++f) {
      folds[f].uses.assign(sets.size(), 1);
      if (f > 0) folds[f].uses[f - 1] = 0;
    }
    double radius_limit = 0.0;
    for (Fold& f : folds) {
      const bool model_fold = &f == &folds[0];
      std::vector<double> correct_radius;
      for (const Candidate& c : all)
        if (c.correct && f.uses[c.set]) correct_radius.push_back(c.radius_diff);
      f.ok = !correct_radius.empty();
      if (!f.ok) continue;
      if (model_fold) {
        rep.correct = static_cast<int>(correct_radius.size());
        rep.max_correct_radius_diff = quantile(correct_radius, 1.0);
      }
      f.radius_threshold = s.threshold_factor * quantile(correct_radius, s.threshold_quantile);
      radius_limit = std::max(radius_limit, f.radius_threshold);
    }
    if (!folds[0].ok) {  // nothing to learn from: no model, nothing of degree d matches
      out.degrees.push_back(rep);
      continue;
    }
    // 2D alignment of the pairs within T_r.
    std::vector<Candidate*> within;
    for (Candidate& c : all)
      if (c.radius_diff <= radius_limit) within.push_back(&c);
    parallelFor(within.size(), [&](std::size_t k) {
      Candidate& c = *within[k];
      c.a2 = align2d(sets[c.set].nodes[c.i], sets[c.set].nodes[c.j], match);
    });
    double mse_limit = 0.0;
    for (Fold& f : folds) {
      if (!f.ok) continue;
      const bool model_fold = &f == &folds[0];
      std::vector<double> correct_mse;
      for (const Candidate* c : within) {
        if (!withinRadius(*c, f)) continue;
        if (model_fold) {
          ++rep.after_radius;
          rep.correct_after_radius += c->correct;
        }
        if (!c->correct) continue;
        if (c->a2.ok) {
          correct_mse.push_back(c->a2.icp.mse);
        } else if (model_fold) {
          ++rep.correct_failed_2d;
        }
      }
      if (model_fold) rep.max_correct_mse2d = quantile(correct_mse, 1.0);
      f.mse2d_threshold = s.threshold_factor * quantile(correct_mse, s.threshold_quantile);
      mse_limit = std::max(mse_limit, f.mse2d_threshold);
    }
    // 3D alignment and error vectors of the pairs within T_e: the classifier's training set.
    std::vector<Candidate*> passed;
    for (Candidate* c : within)
      if (c->a2.ok && c->a2.icp.mse <= mse_limit) passed.push_back(c);
    parallelFor(passed.size(), [&](std::size_t k) {
      Candidate& c = *passed[k];
      c.a3 =
          align3d(sets[c.set].nodes[c.i], sets[c.set].nodes[c.j], c.a2.icp.T_target_source, match);
    });
    for (const Candidate* c : passed)
      if (withinRadius(*c, folds[0]) && c->a2.icp.mse <= folds[0].mse2d_threshold)
        ++rep.after_mse2d;
    // A fold's classifier, fitted on its sets' pairs that pass its thresholds.
    auto fit = [&](const Fold& f, int* correct_rows) {
      std::vector<const Candidate*> rows;
      for (const Candidate* c : passed)
        if (f.uses[c->set] && reachesClassifier(*c, f)) rows.push_back(c);
      Eigen::MatrixXd errors(static_cast<Eigen::Index>(rows.size()), kErrorElements);
      std::vector<int> labels;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        errors.row(static_cast<Eigen::Index>(k)) = errorVector(*rows[k]).transpose();
        labels.push_back(rows[k]->correct ? 1 : 0);
      }
      if (correct_rows != nullptr)
        *correct_rows = static_cast<int>(std::count(labels.begin(), labels.end(), 1));
      return std::make_pair(trainClassifier(errors, labels, s.logistic, s.phi_fit),
                            static_cast<int>(rows.size()));
    };
    DegreeModel model;
    model.radius_threshold = folds[0].radius_threshold;
    model.mse2d_threshold = folds[0].mse2d_threshold;
    const auto [full, rows] = fit(folds[0], &rep.correct_after_mse2d);
    model.classifier = full.classifier;
    model.training_pairs = rows;
    model.training_correct = rep.correct_after_mse2d;
    rep.logistic_converged = full.fit.converged;
    rep.logistic_iterations = full.fit.iterations;
    if (cv) {
      // Each left-out set scored by the model of the others, as a test mine would be.
      std::vector<std::pair<double, bool>> scored;
      for (std::size_t f = 1; f < folds.size(); ++f) {
        if (!folds[f].ok) continue;
        ++rep.cv_folds;
        const NodeClassifier classifier = fit(folds[f], nullptr).first.classifier;
        for (const Candidate* c : passed) {
          if (c->set != f - 1 || !reachesClassifier(*c, folds[f])) continue;
          scored.emplace_back(classifier.probability(errorVector(*c)), c->correct);
        }
      }
      const double t = cheapestThreshold(scored, s.cv_missed_cost, match.accept_probability);
      model.accept_probability = t;
      for (const auto& [p, correct] : scored) {
        ++rep.cv_pairs;
        rep.cv_correct += correct;
        if (p >= t) ++(correct ? rep.cv_kept_correct : rep.cv_kept_incorrect);
      }
    }
    out.model.degrees[d] = model;
    out.degrees.push_back(rep);
  }
  return out;
}

}  // namespace mineloop::matcher
