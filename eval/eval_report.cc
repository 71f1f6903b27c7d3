#include "eval/eval_report.h"

#include <cctype>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "eval/roc_plot.h"

namespace org::eval {

std::string SlugOf(const std::string& name) {
  std::string slug;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      slug += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!slug.empty() && slug.back() != '-') {
      slug += '-';
    }
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  return slug.empty() ? "variant" : slug;
}

void SetOperatingPoint(VariantResult* variant, double target_fpr) {
  variant->operating_index = OperatingPointIndex(variant->curve, target_fpr);
  variant->operating = variant->curve.points[variant->operating_index];
}

nlohmann::json RocPointToJson(const RocPoint& p) {
  return {{"threshold", p.threshold}, {"tpr", p.tpr}, {"fpr", p.fpr}, {"itpr", p.itpr}, {"mifp", p.mifp}};
}

nlohmann::json EvalReport::ToJson() const {
  nlohmann::json j;
  j["format"] = "org-eval-report/1";
  j["created"] = IsoTimestampUtc();
  j["roots"] = roots;
  j["split"] = split;
  j["model"] = model;
  j["calibration"] = calibration;
  j["mifp_rule"] = mifp_rule;
  j["perturbation"] = perturbation_json.is_null() ? nlohmann::json::object() : perturbation_json;
  j["perturbation"]["description"] = perturbation;
  j["frames"] = frames;
  j["frames_with_pair"] = frames_with_pair;
  j["target_fpr"] = target_fpr;
  if (!detector.is_null()) j["detector"] = detector;
  if (!deviation_separability.is_null()) j["deviation_separability"] = deviation_separability;
  j["timings_ms"] = {{"analysis_mean", analysis_ms_mean},
                     {"prepare_mean", prepare_ms_mean},
                     {"tracking_mean", tracking_ms_mean},
                     {"metrics_mean", metrics_ms_mean},
                     {"total_s", total_seconds}};
  const ConfidenceStats& c = confidence;
  j["confidence"] = {{"tau_gc", c.tau_gc},
                     {"points", c.points},
                     {"tracked", c.tracked},
                     {"boxes_with_geometry", c.boxes_with_geometry},
                     {"boxes_below_tau", c.boxes_below_tau},
                     {"fb_median_px", c.fb_median_px},
                     {"fb_p90_px", c.fb_p90_px},
                     {"fb_p99_px", c.fb_p99_px},
                     {"confidence_p01", c.confidence_p01},
                     {"confidence_p10", c.confidence_p10},
                     {"confidence_median", c.confidence_median},
                     {"lost_share_mean", c.lost_share_mean}};
  const YawRefinementStats& y = yaw_refinement;
  j["yaw_refinement"] = {{"enabled", y.enabled},
                         {"pairs", y.pairs},
                         {"applied", y.applied},
                         {"abs_median_rad", y.abs_median_rad},
                         {"abs_p90_rad", y.abs_p90_rad},
                         {"abs_max_rad", y.abs_max_rad}};
  j["variants"] = nlohmann::json::array();
  for (const VariantResult& v : variants) {
    nlohmann::json vj;
    vj["name"] = v.name;
    vj["slug"] = v.slug;
    vj["description"] = v.description;
    vj["frames"] = v.curve.frames;
    vj["frames_with_geometry"] = v.frames_with_geometry;
    vj["obstacle_pixels"] = v.curve.obstacle_pixels;
    vj["floor_pixels"] = v.curve.floor_pixels;
    vj["gt_instances"] = v.curve.gt_instances;
    vj["operating_point"] = RocPointToJson(v.operating);
    vj["curve"] = nlohmann::json::array();
    for (const RocPoint& p : v.curve.points) vj["curve"].push_back(RocPointToJson(p));
    vj["timings_ms"] = {{"score_mean", v.score_ms_mean}};
    if (v.homography) {
      const HomographyStats& h = *v.homography;
      vj["homography"] = {{"attempts", h.attempts},
                          {"failures", h.failures},
                          {"mean_discrepancy_px", h.mean_discrepancy_px},
                          {"median_discrepancy_px", h.median_discrepancy_px},
                          {"mean_inlier_ratio", h.mean_inlier_ratio},
                          {"mean_ms", h.mean_ms}};
    }
    const RoutingStats& r = v.routing;
    vj["routing"] = {{"boxes", r.boxes},
                     {"by_agr", r.by_agr},
                     {"ar_no_geometry", r.ar_no_geometry},
                     {"ar_low_confidence", r.ar_low_confidence},
                     {"share_ar", r.ShareAR()}};
    if (v.breakdown) vj.update(v.breakdown->ToJson());
    j["variants"].push_back(vj);
  }
  if (reference && reference_file) {
    j["reference"] = {{"file", *reference_file}, {"operating_point", RocPointToJson(OperatingPoint(*reference, target_fpr))}};
  }
  return j;
}

std::string EvalReport::Table() const {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-28s %8s %7s %8s %7s %7s  %s\n", "variant", "ITPR %", "MIFP", "TPR %", "FPR %",
                "thresh", "frames (with geometry)");
  out += line;
  out += std::string(94, '-') + "\n";
  for (const VariantResult& v : variants) {
    const RocPoint& p = v.operating;
    std::snprintf(line, sizeof(line), "%-28s %8.2f %7.2f %8.2f %7.2f %7.3f  %zu (%zu)\n", v.name.c_str(), 100 * p.itpr,
                  p.mifp, 100 * p.tpr, 100 * p.fpr, p.threshold, v.curve.frames, v.frames_with_geometry);
    out += line;
  }
  if (reference) {
    const RocPoint p = OperatingPoint(*reference, target_fpr);
    std::snprintf(line, sizeof(line), "%-28s %8.2f %7.2f %8.2f %7.2f %7.3f  (reference curve)\n", "reference",
                  100 * p.itpr, p.mifp, 100 * p.tpr, 100 * p.fpr, p.threshold);
    out += line;
  }
  for (const VariantResult& v : variants) {
    if (!v.homography) continue;
    const HomographyStats& h = *v.homography;
    std::snprintf(line, sizeof(line),
                  "%s: feature H failed on %zu of %zu pairs; vs odometry H: mean %.1f px, median %.1f px "
                  "(floor region), inlier ratio %.2f, %.0f ms per pair\n",
                  v.name.c_str(), h.failures, h.attempts, h.mean_discrepancy_px, h.median_discrepancy_px,
                  h.mean_inlier_ratio, h.mean_ms);
    out += line;
  }
  for (const VariantResult& v : variants) {
    const RoutingStats& r = v.routing;
    if (r.boxes == 0) continue;
    std::snprintf(line, sizeof(line),
                  "%s: %zu boxes, %.1f%% scored by AR (%zu without geometry, %zu with confidence < tau_gc)\n",
                  v.name.c_str(), r.boxes, 100 * r.ShareAR(), r.ar_no_geometry, r.ar_low_confidence);
    out += line;
  }
  if (confidence.boxes_with_geometry > 0) {
    const ConfidenceStats& c = confidence;
    std::snprintf(line, sizeof(line),
                  "confidence: %zu of %zu edge points tracked; fb median %.2f, p90 %.2f, p99 %.2f px; boxes with "
                  "geometry %zu, confidence p1 %.3f, p10 %.3f, median %.3f, %zu below tau_gc %.2f; mean lost share "
                  "%.3f\n",
                  c.tracked, c.points, c.fb_median_px, c.fb_p90_px, c.fb_p99_px, c.boxes_with_geometry,
                  c.confidence_p01, c.confidence_p10, c.confidence_median, c.boxes_below_tau, c.tau_gc,
                  c.lost_share_mean);
    out += line;
  }
  if (yaw_refinement.enabled && yaw_refinement.pairs > 0) {
    const YawRefinementStats& y = yaw_refinement;
    std::snprintf(line, sizeof(line),
                  "yaw refinement: %zu of %zu pairs corrected; |correction| median %.2f, p90 %.2f, max %.2f mrad\n",
                  y.applied, y.pairs, 1e3 * y.abs_median_rad, 1e3 * y.abs_p90_rad, 1e3 * y.abs_max_rad);
    out += line;
  }
  if (!deviation_separability.is_null()) {
    std::snprintf(line, sizeof(line),
                  "deviation angle: AUC %.3f, %d obstacle boxes (median %.3f rad) against %d floor boxes (median "
                  "%.3f rad)\n",
                  deviation_separability["auc"].get<double>(), deviation_separability["obstacle_boxes"].get<int>(),
                  deviation_separability["obstacle_median_rad"].get<double>(),
                  deviation_separability["floor_boxes"].get<int>(),
                  deviation_separability["floor_median_rad"].get<double>());
    out += line;
    std::snprintf(line, sizeof(line), "parallax height: AUC %.3f, median %.3f m on obstacle boxes, %.3f m on floor boxes\n",
                  deviation_separability["parallax_height_auc"].get<double>(),
                  deviation_separability["obstacle_median_height_m"].get<double>(),
                  deviation_separability["floor_median_height_m"].get<double>());
    out += line;
  }
  std::snprintf(line, sizeof(line), "operating point: FPR nearest %.1f%%; MIFP rule: %s; perturbation: %s\n",
                100 * target_fpr, mifp_rule.c_str(), perturbation.c_str());
  out += line;
  return out;
}

std::string EvalReport::BreakdownTable() const {
  for (const VariantResult& v : variants) {
    if (v.name != breakdown_variant || !v.breakdown) continue;
    char line[256];
    std::snprintf(line, sizeof(line), "%s at its operating point (threshold %.3f):\n", v.name.c_str(),
                  v.breakdown->threshold);
    return line + v.breakdown->Table();
  }
  return "";
}

void EvalReport::Write(const std::filesystem::path& output_dir) const {
  for (const VariantResult& v : variants) WriteRocCsv(output_dir / ("roc_" + v.slug + ".csv"), v.curve);
  std::vector<RocSeries> series;
  for (const VariantResult& v : variants) {
    RocSeries s;
    s.name = v.name;
    s.curve = v.curve;
    s.operating_index = v.operating_index;
    series.push_back(std::move(s));
  }
  if (reference) {
    RocSeries s;
    s.name = "reference: " + std::filesystem::path(reference_file.value_or("")).filename().string();
    s.curve = *reference;
    s.operating_index = OperatingPointIndex(*reference, target_fpr);
    s.dashed = true;
    s.color = cv::Scalar(110, 110, 110);
    series.push_back(std::move(s));
  }
  RocPlotOptions plot;
  plot.target_fpr = target_fpr;
  plot.title = "Pixel ROC, " + split + " split (" + std::to_string(frames) + " frames)" +
               (perturbation == "none" ? std::string() : ", " + perturbation);
  WriteImageAtomic(output_dir / "roc.png", DrawRocPlot(series, plot));
  WriteFileAtomic(output_dir / "report.json", ToJson().dump(1) + "\n");
  if (diagnosis) {
    nlohmann::json d = *diagnosis;
    d["variant"] = diagnosis_variant;
    WriteFileAtomic(output_dir / "diagnosis.json", d.dump(1) + "\n");
  }
}

}  // namespace org::eval
