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

}  // namespace

TrainingResult train(const std::vector<LabelledSet>& sets, const MatchSettings& match,
                     const TrainingSettings& s) {
  TrainingResult out;
  std::set<int> degrees;
  for (const LabelledSet& set : sets)
    for (const PreparedNode& n : set.nodes) degrees.insert(n.degree);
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
    std::vector<double> correct_radius;
    for (const Candidate& c : all)
      if (c.correct) correct_radius.push_back(c.radius_diff);
    rep.correct = static_cast<int>(correct_radius.size());
    if (rep.correct == 0) {  // nothing to learn from: no model, nothing of degree d matches
      out.degrees.push_back(rep);
      continue;
    }
    DegreeModel model;
    rep.max_correct_radius_diff = quantile(correct_radius, 1.0);
    model.radius_threshold = s.threshold_factor * quantile(correct_radius, s.threshold_quantile);
    // 2D alignment of the pairs within T_r.
    std::vector<Candidate*> within;
    for (Candidate& c : all)
      if (c.radius_diff <= model.radius_threshold) within.push_back(&c);
    parallelFor(within.size(), [&](std::size_t k) {
      Candidate& c = *within[k];
      c.a2 = align2d(sets[c.set].nodes[c.i], sets[c.set].nodes[c.j], match);
    });
    rep.after_radius = static_cast<int>(within.size());
    std::vector<double> correct_mse;
    for (const Candidate* c : within) {
      rep.correct_after_radius += c->correct;
      if (!c->correct) continue;
      if (c->a2.ok) {
        correct_mse.push_back(c->a2.icp.mse);
      } else {
        ++rep.correct_failed_2d;
      }
    }
    rep.max_correct_mse2d = quantile(correct_mse, 1.0);
    model.mse2d_threshold = s.threshold_factor * quantile(correct_mse, s.threshold_quantile);
    // 3D alignment and error vectors of the pairs within T_e: the classifier's training set.
    std::vector<Candidate*> passed;
    for (Candidate* c : within)
      if (c->a2.ok && c->a2.icp.mse <= model.mse2d_threshold) passed.push_back(c);
    parallelFor(passed.size(), [&](std::size_t k) {
      Candidate& c = *passed[k];
      c.a3 =
          align3d(sets[c.set].nodes[c.i], sets[c.set].nodes[c.j], c.a2.icp.T_target_source, match);
    });
    std::vector<Candidate*> rows;
    for (Candidate* c : passed)
      if (c->a3.ok) rows.push_back(c);
    rep.after_mse2d = static_cast<int>(passed.size());
    Eigen::MatrixXd errors(static_cast<Eigen::Index>(rows.size()), kErrorElements);
    std::vector<int> labels;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Candidate& c = *rows[k];
      errors.row(static_cast<Eigen::Index>(k)) << c.radius_diff, c.a2.icp.mse, c.a3.icp.mse,
          c.a3.normal_angle;
      labels.push_back(c.correct ? 1 : 0);
      rep.correct_after_mse2d += c.correct;
    }
    const ClassifierFit fit = trainClassifier(errors, labels, s.logistic);
    model.classifier = fit.classifier;
    model.training_pairs = static_cast<int>(rows.size());
    model.training_correct = rep.correct_after_mse2d;
    rep.logistic_converged = fit.fit.converged;
    rep.logistic_iterations = fit.fit.iterations;
    out.model.degrees[d] = model;
    out.degrees.push_back(rep);
  }
  return out;
}

}  // namespace mineloop::matcher
