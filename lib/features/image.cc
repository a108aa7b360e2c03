#include "features/image.h"

#include <algorithm>
#include <cmath>

#include "core/config.h"

namespace rmx::features {

std::vector<std::string> PixelNames(const ImageGeometry& g) {
  return core::ImageDomainDimensions(g.width, g.height, g.channels);
}

namespace {
uint8_t Clamp8(double v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); }
}  // namespace

Result<Image> RowToImage(const Eigen::Ref<const Eigen::VectorXd>& row, const ImageGeometry& g) {
  if (g.width <= 0 || g.height <= 0 || (g.channels != 1 && g.channels != 3 && g.channels != 4))
    return Status::InvalidArgument("bad image geometry " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                                   "x" + std::to_string(g.channels));
  if (row.size() != g.size())
    return Status::InvalidArgument("image row holds " + std::to_string(row.size()) + " values, geometry needs " +
                                   std::to_string(g.size()));
  if (!row.allFinite()) return Status::InvalidArgument("image row holds missing (NaN) pixels");
  Image img{cv::Mat(g.height, g.width, CV_8UC3), cv::Mat(g.height, g.width, CV_8UC1, cv::Scalar(255))};
  long k = 0;
  for (int y = 0; y < g.height; y++)
    for (int x = 0; x < g.width; x++) {
      cv::Vec3b& p = img.bgr.at<cv::Vec3b>(y, x);
      if (g.channels == 1) {
        p[0] = p[1] = p[2] = Clamp8(row[k++]);
        continue;
      }
      p[2] = Clamp8(row[k++]);
      p[1] = Clamp8(row[k++]);
      p[0] = Clamp8(row[k++]);
      if (g.channels == 4) img.mask.at<uint8_t>(y, x) = row[k++] > 0 ? 255 : 0;
    }
  return img;
}

Eigen::VectorXd ImageToRow(const Image& image, const ImageGeometry& g) {
  Eigen::VectorXd row(g.size());
  long k = 0;
  for (int y = 0; y < g.height; y++)
    for (int x = 0; x < g.width; x++) {
      const cv::Vec3b p = image.bgr.at<cv::Vec3b>(y, x);
      if (g.channels == 1) {
        row[k++] = (double(p[0]) + p[1] + p[2]) / 3.0;
        continue;
      }
      row[k++] = p[2];
      row[k++] = p[1];
      row[k++] = p[0];
      if (g.channels == 4) row[k++] = image.mask.empty() ? 255 : (image.mask.at<uint8_t>(y, x) ? 255 : 0);
    }
  return row;
}

}  // namespace rmx::features
