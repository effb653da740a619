#include "matcher/paper_model.hpp"

#include <cmath>

#include "common/json_fields.hpp"

namespace mineloop::matcher {
namespace {

using PD = ParamDecl;
constexpr PD::Type kFloat = PD::Type::kFloat, kInt = PD::Type::kInt, kBool = PD::Type::kBool;

}  // namespace

const std::vector<ParamDecl>& paperParams() {
  static const std::vector<ParamDecl> decls = {
      {"accept_probability", kFloat, "", 0.1, 0.0, 1.0,
       "A pair stays a candidate match when the classifier gives P >= this"},
      {"start_rotations", kInt, "", 8, 1, 64,
       "2D TrICP start rotations, 360/n deg apart about the Voronoi nodes"},
      {"select_start_by_psi", kBool, "", 0, 0, 1,
       "Keep the 2D start with the smallest psi(xi) rather than the smallest trimmed MSE (the "
       "paper's rule)"},
      {"threshold_factor", kFloat, "", 1.5, 1.0, 10.0,
       "T_r and T_e are this times the largest value seen in a correct training match"},
      {"threshold_quantile", kFloat, "", 1.0, 0.5, 1.0,
       "T_r and T_e from this quantile of the correct training matches' values instead of the "
       "largest (1: the largest, the paper's rule)"},
      {"robust_phi", kBool, "", 0, 0, 1,
       "Fit the class Gaussians of each Phi_i by median and 1.4826 x MAD instead of mean and "
       "standard deviation (the paper's rule), so that the few correct training matches a "
       "failed detection or alignment put far off do not widen them"},
      {"cv_missed_cost", kFloat, "", 0.0, 0.0, 1000.0,
       "> 0: each degree's acceptance threshold is learnt by leave-one-mine-out "
       "cross-validation on the training mines, the P >= accept_probability that minimises "
       "this x (correct matches missed) + (incorrect ones kept); 0: accept_probability for "
       "every degree (the paper's rule)"},
      {"positive_weight", kFloat, "", 2.0, 0.1, 100.0,
       "Weight of correct matches in the logistic regression's likelihood"},
      {"map2d_range", kFloat, "m", 10.0, 2.0, 100.0,
       "2D local-map points farther than this from the node are not matched"},
      {"scan3d_range", kFloat, "m", 15.0, 2.0, 100.0,
       "3D points farther than this from the node (horizontally) are not matched"},
  };
  static const std::vector<ParamDecl> all = [] {
    std::vector<ParamDecl> d = decls;
    d.insert(d.end(), retrievalParams().begin(), retrievalParams().end());
    return d;
  }();
  return all;
}

PaperConfig paperConfig(const ParamValues& v) {
  PaperConfig c;
  c.match.accept_probability = v.get("accept_probability");
  c.match.start_rotations = v.getInt("start_rotations");
  c.match.select_start_by_psi = v.getBool("select_start_by_psi");
  c.training.threshold_factor = v.get("threshold_factor");
  c.training.threshold_quantile = v.get("threshold_quantile");
  c.training.phi_fit = v.getBool("robust_phi") ? GaussianFit::kRobust : GaussianFit::kMoments;
  c.training.cv_missed_cost = v.get("cv_missed_cost");
  c.training.logistic.positive_weight = v.get("positive_weight");
  c.prepare.map2d_range = v.get("map2d_range");
  c.prepare.scan3d_range = v.get("scan3d_range");
  c.retrieval = retrievalSettings(v);
  return c;
}

nlohmann::json paperModelJson(const TrainingResult& result, const PaperConfig& c) {
  nlohmann::json j;
  j["format"] = "mineloop.model/1";
  j["settings"] = {
      {"accept_probability", c.match.accept_probability},
      {"start_rotations", c.match.start_rotations},
      {"select_start_by_psi", c.match.select_start_by_psi},
      {"lambda_2d", c.match.icp2d.lambda},
      {"lambda_3d", c.match.icp3d.lambda},
      {"threshold_factor", c.training.threshold_factor},
      {"threshold_quantile", c.training.threshold_quantile},
      {"phi_fit", c.training.phi_fit == GaussianFit::kRobust ? "robust" : "moments"},
      {"cv_missed_cost", c.training.cv_missed_cost},
      {"positive_weight", c.training.logistic.positive_weight},
      {"map2d_range_m", c.prepare.map2d_range},
      {"scan3d_range_m", c.prepare.scan3d_range}};
  if (c.retrieval.k > 0)
    j["settings"]["retrieval"] = {{"k", c.retrieval.k},
                                  {"range_m", c.retrieval.range},
                                  {"ring_width_m", c.retrieval.ring_width},
                                  {"cell_m", c.retrieval.cell},
                                  {"radius_weight_per_m", c.retrieval.radius_weight}};
  j["degrees"] = nlohmann::json::object();
  for (const DegreeTrainingReport& rep : result.degrees) {
    nlohmann::json d;
    d["training_pairs"] = rep.pairs;
    d["training_correct"] = rep.correct;
    d["after_radius"] = {{"pairs", rep.after_radius}, {"correct", rep.correct_after_radius}};
    d["after_mse2d"] = {{"pairs", rep.after_mse2d}, {"correct", rep.correct_after_mse2d}};
    d["correct_failed_2d"] = rep.correct_failed_2d;
    d["max_correct_radius_diff_m"] = rep.max_correct_radius_diff;
    d["max_correct_mse2d_m2"] = rep.max_correct_mse2d;
    if (rep.cv_folds > 0)
      d["cross_validation"] = {{"folds", rep.cv_folds},
                               {"pairs", rep.cv_pairs},
                               {"correct", rep.cv_correct},
                               {"kept_incorrect", rep.cv_kept_incorrect},
                               {"kept_correct", rep.cv_kept_correct}};
    const auto found = result.model.degrees.find(rep.degree);
    if (found == result.model.degrees.end()) {
      d["model"] = nullptr;  // no correct training match of this degree
    } else {
      const DegreeModel& m = found->second;
      nlohmann::json phi = nlohmann::json::array();
      for (std::size_t e = 0; e < m.classifier.phi.size(); ++e) {
        const GaussianTwoClass& g = m.classifier.phi[e];
        phi.push_back({{"element", errorName(static_cast<int>(e))},
                       {"mu_pos", g.mu_pos},
                       {"sigma_pos", g.sigma_pos},
                       {"n_pos", g.n_pos},
                       {"mu_neg", g.mu_neg},
                       {"sigma_neg", g.sigma_neg},
                       {"n_neg", g.n_neg}});
      }
      const Eigen::VectorXd& w = m.classifier.logistic.w;
      d["model"] = {
          {"radius_threshold_m", m.radius_threshold},
          {"mse2d_threshold_m2", m.mse2d_threshold},
          {"phi", phi},
          {"weights", std::vector<double>(w.data(), w.data() + w.size())},
          {"accept_probability",
           m.accept_probability ? nlohmann::json(*m.accept_probability) : nlohmann::json(nullptr)},
          {"logistic_converged", rep.logistic_converged},
          {"logistic_iterations", rep.logistic_iterations}};
    }
    j["degrees"][std::to_string(rep.degree)] = d;
  }
  return j;
}

PaperModel paperModelFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != "mineloop.model/1")
    throw InputError(source + ": not a mineloop model (format mineloop.model/1)");
  PaperModel out;
  const nlohmann::json& s = jsonField(j, "settings", source);
  const std::string ws = source + ": settings";
  out.config.match.accept_probability = jsonNumber(s, "accept_probability", ws);
  out.config.match.start_rotations = static_cast<int>(jsonNumber(s, "start_rotations", ws));
  const nlohmann::json& psi = jsonField(s, "select_start_by_psi", ws);
  if (!psi.is_boolean()) throw InputError(ws + ": \"select_start_by_psi\" is not true/false");
  out.config.match.select_start_by_psi = psi.get<bool>();
  out.config.match.icp2d.lambda = jsonNumber(s, "lambda_2d", ws);
  out.config.match.icp3d.lambda = jsonNumber(s, "lambda_3d", ws);
  out.config.training.threshold_factor = jsonNumber(s, "threshold_factor", ws);
  out.config.training.threshold_quantile = jsonNumber(s, "threshold_quantile", ws);
  // Model files from before the option have no "phi_fit": theirs was the paper's rule.
  const nlohmann::json phi_fit = s.value("phi_fit", nlohmann::json("moments"));
  if (phi_fit != "moments" && phi_fit != "robust")
    throw InputError(ws + ": \"phi_fit\" is not \"moments\" or \"robust\"");
  out.config.training.phi_fit =
      phi_fit == "robust" ? GaussianFit::kRobust : GaussianFit::kMoments;
  if (s.contains("cv_missed_cost"))
    out.config.training.cv_missed_cost = jsonNumber(s, "cv_missed_cost", ws);
  out.config.training.logistic.positive_weight = jsonNumber(s, "positive_weight", ws);
  out.config.prepare.map2d_range = jsonNumber(s, "map2d_range_m", ws);
  out.config.prepare.scan3d_range = jsonNumber(s, "scan3d_range_m", ws);
  if (s.contains("retrieval")) {
    const nlohmann::json& r = s["retrieval"];
    const std::string wr = ws + ".retrieval";
    RetrievalSettings& rs = out.config.retrieval;
    const double k = jsonNumber(r, "k", wr);
    rs.range = jsonNumber(r, "range_m", wr);
    rs.ring_width = jsonNumber(r, "ring_width_m", wr);
    rs.cell = jsonNumber(r, "cell_m", wr);
    rs.radius_weight = jsonNumber(r, "radius_weight_per_m", wr);
    if (!(k >= 1.0 && k <= 100000.0 && k == std::floor(k)) || !(rs.range > 0.0) ||
        !(rs.ring_width > 0.0) || !(rs.cell > 0.0) || !(rs.radius_weight >= 0.0))
      throw InputError(wr + ": k an integer in [1, 100000], range_m, ring_width_m and cell_m "
                            "> 0 and radius_weight_per_m >= 0 expected");
    rs.k = static_cast<int>(k);
  }
  if (out.config.match.start_rotations < 1 || out.config.match.accept_probability < 0.0 ||
      out.config.match.accept_probability > 1.0)
    throw InputError(ws + ": start_rotations >= 1 and accept_probability in [0, 1] expected");
  const nlohmann::json& degrees = jsonField(j, "degrees", source);
  if (!degrees.is_object()) throw InputError(source + ": \"degrees\" is not an object");
  for (const auto& [key, d] : degrees.items()) {
    const std::string wd = source + ": degree " + key;
    int degree = 0;
    try {
      degree = std::stoi(key);
    } catch (const std::exception&) {
      throw InputError(wd + ": the key is not a degree");
    }
    const nlohmann::json& m = jsonField(d, "model", wd);
    if (m.is_null()) continue;
    DegreeModel dm;
    dm.radius_threshold = jsonNumber(m, "radius_threshold_m", wd);
    dm.mse2d_threshold = jsonNumber(m, "mse2d_threshold_m2", wd);
    if (m.contains("accept_probability") && !m["accept_probability"].is_null()) {
      const double t = jsonNumber(m, "accept_probability", wd);
      if (!(t >= 0.0 && t <= 1.0)) throw InputError(wd + ": accept_probability not in [0, 1]");
      dm.accept_probability = t;
    }
    const nlohmann::json& phi = jsonField(m, "phi", wd);
    const nlohmann::json& w = jsonField(m, "weights", wd);
    if (!phi.is_array() || phi.size() != kErrorElements || !w.is_array() ||
        w.size() != kErrorElements + 1)
      throw InputError(wd + ": expected " + std::to_string(kErrorElements) +
                       " Phi entries and " + std::to_string(kErrorElements + 1) +
                       " weights");
    for (const nlohmann::json& p : phi) {
      GaussianTwoClass g;
      g.mu_pos = jsonNumber(p, "mu_pos", wd);
      g.sigma_pos = jsonNumber(p, "sigma_pos", wd);
      g.n_pos = static_cast<int>(jsonNumber(p, "n_pos", wd));
      g.mu_neg = jsonNumber(p, "mu_neg", wd);
      g.sigma_neg = jsonNumber(p, "sigma_neg", wd);
      g.n_neg = static_cast<int>(jsonNumber(p, "n_neg", wd));
      if (!(g.sigma_pos > 0.0) || !(g.sigma_neg > 0.0))
        throw InputError(wd + ": a Phi sigma is not positive");
      dm.classifier.phi.push_back(g);
    }
    dm.classifier.logistic.w.resize(static_cast<Eigen::Index>(w.size()));
    for (std::size_t k = 0; k < w.size(); ++k) {
      if (!w[k].is_number()) throw InputError(wd + ": a weight is not a number");
      dm.classifier.logistic.w(static_cast<Eigen::Index>(k)) = w[k].get<double>();
    }
    out.model.degrees[degree] = dm;
  }
  return out;
}

}  // namespace mineloop::matcher
