#include "features/image_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "unit/core/test_util.h"

namespace rmx::features {
namespace {
namespace fs = std::filesystem;

class ImageFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rmx-imgfolder-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& rel, const cv::Mat& m) {
    fs::create_directories((dir_ / rel).parent_path());
    ASSERT_TRUE(cv::imwrite((dir_ / rel).string(), m));
  }
  void WriteText(const std::string& rel, const std::string& text) {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << text;
  }
  fs::path dir_;
};

TEST_F(ImageFolderTest, FolderPerLabelWithMasksAndBadFiles) {
  Write("red/a.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 255)));
  cv::Mat mask(8, 8, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 4, 4)).setTo(255);
  Write("red/a_mask.png", mask);
  Write("blue/b.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(255, 0, 0)));
  Write("blue/big.png", cv::Mat(9, 8, CV_8UC3, cv::Scalar(255, 0, 0)));       // wrong size
  Write("blue/c.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(255, 0, 0)));
  Write("blue/c_mask.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));             // empty mask
  WriteText("blue/broken.png", "this is not a png");                           // corrupt
  auto f = LoadImageFolder(dir_.string());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_EQ(f->images.size(), 2u);
  EXPECT_EQ(f->images[0].label, "blue");
  EXPECT_EQ(f->images[0].context_id, "b");
  EXPECT_EQ(f->images[1].label, "red");
  EXPECT_TRUE(f->images[1].has_mask);
  EXPECT_EQ(cv::countNonZero(f->images[1].image.mask), 16);
  ASSERT_EQ(f->skipped.size(), 3u);
  std::string reasons;
  for (const auto& s : f->skipped) reasons += fs::path(s.path).filename().string() + ": " + s.reason + "\n";
  EXPECT_TRUE(test::Contains(reasons, "big.png: size 8x9, expected 8x8"));
  EXPECT_TRUE(test::Contains(reasons, "c.png: mask"));
  EXPECT_TRUE(test::Contains(reasons, "is empty"));
  EXPECT_TRUE(test::Contains(reasons, "broken.png: unreadable or corrupt image"));
  // With a mask somewhere, the geometry has a mask channel; the unmasked image is all object.
  EXPECT_EQ(f->geometry().channels, 4);
  core::Dataset d = f->ToDataset();
  EXPECT_EQ(d.size(), 2);
  EXPECT_EQ(d.x.cols(), 8 * 8 * 4);
  EXPECT_DOUBLE_EQ(d.x(0, 3), 255);  // blue's first pixel: mask channel set
  EXPECT_DOUBLE_EQ(d.x(0, 2), 255);  // B
  EXPECT_TRUE(d.Validate().ok());
}

TEST_F(ImageFolderTest, CsvWithContextIdsAndMissingFiles) {
  Write("img/1.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 255, 0)));
  Write("img/2.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 255)));
  WriteText("labels.csv", "file,label,context_id\nimg/1.png,green,s1\nimg/2.png,,s2\nimg/3.png,red,s3\nimg/4.png,red\n");
  auto f = LoadImageFolder(dir_.string(), 4, 4);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_EQ(f->images.size(), 2u);
  EXPECT_EQ(f->images[0].context_id, "s1");
  EXPECT_EQ(f->images[1].label, "");  // unlabelled: a shared-context observation
  ASSERT_EQ(f->skipped.size(), 2u);
  EXPECT_TRUE(test::Contains(f->skipped[0].reason, "expected 3 cells"));
  EXPECT_TRUE(test::Contains(f->skipped[1].reason, "no such file"));
  EXPECT_EQ(f->geometry().channels, 3);
}

TEST_F(ImageFolderTest, MissingDirectoryAndBadHeader) {
  EXPECT_TRUE(test::IsError(LoadImageFolder((dir_ / "nope").string()), Code::kNotFound, "no such directory"));
  WriteText("labels.csv", "path,class\n");
  EXPECT_TRUE(test::IsError(LoadImageFolder(dir_.string()), Code::kInvalidArgument, "`file` and `label`"));
}

}  // namespace
}  // namespace rmx::features
