#include "sim/contact_sheet.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::sim {

bool ContactSheetOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!split.empty() && split != "train" && split != "test") return fail("split must be train, test or empty");
  if (frames_per_sequence < 1) return fail("frames_per_sequence must be >= 1");
  if (thumb_width < 32 || thumb_width > 4096) return fail("thumb_width must be in 32..4096");
  if (columns < 1) return fail("columns must be >= 1");
  if (max_sequences < 1) return fail("max_sequences must be >= 1");
  return true;
}

cv::Mat LabelOverlay(const cv::Mat& bgr, const cv::Mat& label) {
  ORG_CHECK(label.type() == CV_8UC1 && label.size() == bgr.size()) << "label must be 8-bit and match the image";
  cv::Mat out = bgr.clone();
  cv::Mat obstacles = label > 1;
  for (int y = 0; y < out.rows; ++y) {
    auto* p = out.ptr<cv::Vec3b>(y);
    const auto* l = label.ptr<uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (l[x] == 1) {
        p[x] = cv::Vec3b(static_cast<uint8_t>(p[x][0] * 0.6), static_cast<uint8_t>(p[x][1] * 0.6 + 0.4 * 255),
                         static_cast<uint8_t>(p[x][2] * 0.6));
      } else if (l[x] > 1) {
        p[x] = cv::Vec3b(static_cast<uint8_t>(p[x][0] * 0.3), static_cast<uint8_t>(p[x][1] * 0.3),
                         static_cast<uint8_t>(p[x][2] * 0.3 + 0.7 * 255));
      }
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(obstacles, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), 1);
  return out;
}

cv::Mat MakeContactSheet(const std::filesystem::path& root, const ContactSheetOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("contact sheet: " + why);
  const Dataset dataset = Dataset::Open(root);
  std::vector<SequenceId> ids = dataset.Sequences(options.split);
  if (ids.empty()) throw UsageError(root.string() + ": no sequences found" +
                                    (options.split.empty() ? "" : " in split " + options.split));
  if (static_cast<int>(ids.size()) > options.max_sequences) ids.resize(options.max_sequences);
  std::vector<cv::Mat> cells;
  for (const SequenceId& id : ids) {
    const Sequence seq = Sequence::Open(root, id);
    std::vector<size_t> labelled;
    for (size_t i = 0; i < seq.size(); ++i)
      if (seq.frames()[i].label_path) labelled.push_back(i);
    if (labelled.empty())
      for (size_t i = 0; i < seq.size(); ++i) labelled.push_back(i);
    const int n = std::min<int>(options.frames_per_sequence, static_cast<int>(labelled.size()));
    for (int k = 0; k < n; ++k) {
      const size_t index = labelled[n == 1 ? 0 : (labelled.size() - 1) * k / (n - 1)];
      const cv::Mat image = seq.ReadImage(index);
      const std::optional<cv::Mat> label = seq.ReadLabel(index);
      const cv::Mat overlay = label ? LabelOverlay(image, *label) : image;
      const double scale = static_cast<double>(options.thumb_width) / image.cols;
      cv::Mat a, b, cell;
      cv::resize(image, a, cv::Size(), scale, scale, cv::INTER_AREA);
      cv::resize(overlay, b, cv::Size(), scale, scale, cv::INTER_AREA);
      cv::hconcat(a, b, cell);
      const std::string text = id.scene + "/" + id.seq + " #" + std::to_string(seq.frames()[index].number);
      cv::putText(cell, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 3);
      cv::putText(cell, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1);
      cells.push_back(cell);
    }
  }
  const int cw = cells.front().cols, ch = cells.front().rows, gap = 4;
  const int cols = std::min<int>(options.columns, static_cast<int>(cells.size()));
  const int rows = (static_cast<int>(cells.size()) + cols - 1) / cols;
  cv::Mat sheet(rows * (ch + gap) + gap, cols * (cw + gap) + gap, CV_8UC3, cv::Scalar(40, 40, 40));
  for (size_t i = 0; i < cells.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    cv::Mat resized = cells[i];
    if (resized.size() != cv::Size(cw, ch)) cv::resize(cells[i], resized, cv::Size(cw, ch));
    resized.copyTo(sheet(cv::Rect(gap + c * (cw + gap), gap + r * (ch + gap), cw, ch)));
  }
  return sheet;
}

int RunContactSheetImpl(const std::filesystem::path& root, const std::filesystem::path& out,
                        const ContactSheetOptions& options) {
  const cv::Mat sheet = MakeContactSheet(root, options);
  WriteImageAtomic(out, sheet);
  Log().info("contact sheet: {}x{} px written to {}", sheet.cols, sheet.rows, out.string());
  return 0;
}

}  // namespace org::sim
