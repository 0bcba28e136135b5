#include "voxmatch/io/camera_yaml.hpp"

#include <opencv2/core.hpp>

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::replaced;

using test::TempDir;

TEST(CameraYaml, ReadsRosCameraInfoWithExtrinsic) {
  TempDir dir;
  test::writeText(dir / "camera.yaml", test::validSessionFiles().camera_yaml);
  const Camera c = readCamera(dir / "camera.yaml");
  EXPECT_EQ(c.width_px, 640);
  EXPECT_EQ(c.height_px, 480);
  EXPECT_EQ(c.K(0, 0), 320);
  EXPECT_EQ(c.K(1, 2), 240);
  EXPECT_EQ(c.distortion_model, DistortionModel::kPlumbBob);
  EXPECT_EQ(c.distortion[1], -0.002);
  // Camera z (optical axis) is body x; camera x is body −y; camera y is body −z.
  EXPECT_NEAR(
      (c.body_from_camera.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
      0.0, 1e-12);
  EXPECT_NEAR(
      (c.body_from_camera.rotation() * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitY()).norm(),
      0.0, 1e-12);
  EXPECT_EQ(c.body_from_camera.translation(), Eigen::Vector3d(0.1, 0, 0.1));
}

TEST(CameraYaml, WriteThenReadIsTheSameCamera) {
  TempDir dir;
  test::writeText(dir / "in.yaml", test::validSessionFiles().camera_yaml);
  const Camera c = readCamera(dir / "in.yaml");
  writeCamera(dir / "out.yaml", c);
  const Camera back = readCamera(dir / "out.yaml");
  EXPECT_EQ(back.width_px, c.width_px);
  EXPECT_EQ(back.K, c.K);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.distortion_model, c.distortion_model);
  EXPECT_TRUE(back.body_from_camera.isApprox(c.body_from_camera, 1e-15));
  EXPECT_EQ(formatCamera(back), formatCamera(c));
}

TEST(CameraYaml, ReadsOpenCvFileStorage) {
  TempDir dir;
  const auto file = (dir / "opencv.yaml").string();
  {
    cv::FileStorage fs(file, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 319.5, 0, 505, 239.5, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << -0.2, 0.05, 0.001, 0.002, 0);
    cv::Mat t = cv::Mat::eye(4, 4, CV_64F);
    t.at<double>(2, 3) = 0.08;
    fs << "body_from_camera" << t;
  }
  const Camera c = readCamera(file);
  EXPECT_EQ(c.K(1, 1), 505);
  EXPECT_EQ(c.K(0, 2), 319.5);
  EXPECT_EQ(c.distortion_model, DistortionModel::kPlumbBob);
  EXPECT_EQ(c.distortion[0], -0.2);
  EXPECT_EQ(c.body_from_camera.translation().z(), 0.08);
}

TEST(CameraYaml, OpenCvFileWithoutExtrinsicIsAnError) {
  TempDir dir;
  const auto file = (dir / "opencv.yaml").string();
  {
    cv::FileStorage fs(file, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
  }
  EXPECT_DATA_ERROR((void)readCamera(file), "opencv.yaml", "missing field (body_from_camera)");
}

class CameraYamlError : public ::testing::Test {
 protected:
  void expectError(const std::string& text, const std::string& where, const std::string& what) {
    test::writeText(dir_ / "camera.yaml", text);
    EXPECT_DATA_ERROR((void)readCamera(dir_ / "camera.yaml"), "camera.yaml" + where, what);
  }
  const std::string good_ = test::validSessionFiles().camera_yaml;
  TempDir dir_;
};

TEST_F(CameraYamlError, MissingFileOrField) {
  EXPECT_DATA_ERROR((void)readCamera(dir_ / "nope.yaml"), "nope.yaml", "file not found");
  expectError(replaced(good_, "image_height: 480\n", ""), ":1", "missing field (image_height)");
  expectError(good_.substr(0, good_.find("body_from_camera")), ":1",
              "missing field (body_from_camera)");
}

TEST_F(CameraYamlError, MalformedNumberNamesItsLine) {
  expectError(replaced(good_, "[320, 0, 320,", "[320, 0, 3x0,"), ":6",
              "camera_matrix: malformed number (3x0)");
  expectError(replaced(good_, "image_width: 640", "image_width: wide"), ":1",
              "image_width: malformed integer (wide)");
  expectError(replaced(good_, "[0.1, 0, 0.1]", "[0.1, .nan, 0.1]"), ":13", "not finite");
}

TEST_F(CameraYamlError, InvalidCameraMatrix) {
  expectError(replaced(good_, "[320, 0, 320, 0, 320, 240, 0, 0, 1]",
                       "[320, 0, 320, 0, -320, 240, 0, 0, 1]"),
              ":", "invalid camera (camera_matrix focal lengths must be positive");
  expectError(
      replaced(good_, "[320, 0, 320, 0, 320, 240, 0, 0, 1]", "[320, 0, 320, 0, 320, 240, 0, 1, 1]"),
      ":", "not of the form");
  expectError(replaced(good_, "[320, 0, 320, 0, 320, 240, 0, 0, 1]", "[320, 0, 320, 0, 320]"), ":6",
              "camera_matrix: expected 9 numbers");
}

TEST_F(CameraYamlError, DistortionModelAndCoefficients) {
  expectError(replaced(good_, "plumb_bob", "fisheye"), ":7",
              "unsupported distortion_model (use plumb_bob or none) (fisheye)");
  expectError(replaced(good_, "[0.01, -0.002, 0.0005, -0.0003, 0.0001]", "[0.01, -0.002]"), ":",
              "plumb_bob needs 5 distortion_coefficients");
  expectError(replaced(good_, "plumb_bob", "none"), ":",
              "distortion_model none with non-zero distortion_coefficients");
}

TEST_F(CameraYamlError, RowsAndColsMustMatchTheData) {
  expectError(replaced(good_, "  rows: 3\n  cols: 3\n", "  rows: 3\n  cols: 4\n"), ":4",
              "camera_matrix: rows x cols does not match the number of data values (3x4 vs 9)");
  expectError(replaced(good_, "  rows: 1\n  cols: 5\n", "  rows: 1\n  cols: 4\n"), ":9",
              "distortion_coefficients: rows x cols does not match");
}

TEST(CameraYaml, EmptyDistortionModelMeansNone) {
  TempDir dir;
  std::string text = replaced(test::validSessionFiles().camera_yaml, "plumb_bob", "");
  text = replaced(text, "[0.01, -0.002, 0.0005, -0.0003, 0.0001]", "[0, 0, 0, 0, 0]");
  test::writeText(dir / "camera.yaml", text);
  EXPECT_EQ(readCamera(dir / "camera.yaml").distortion_model, DistortionModel::kNone);
}

TEST(CameraYaml, OpenCvExtrinsicMustBeRigid) {
  TempDir dir;
  const auto file = (dir / "opencv.yaml").string();
  {
    cv::FileStorage fs(file, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
    cv::Mat t = cv::Mat::eye(4, 4, CV_64F);
    t.at<double>(0, 0) = 2.0;
    fs << "body_from_camera" << t;
  }
  EXPECT_DATA_ERROR((void)readCamera(file), "opencv.yaml",
                    "body_from_camera: not a rigid transform");
}

TEST(CameraYaml, OpenCvExtrinsicMapReadsNumbersOnly) {
  // body_from_camera as a translation/quaternion map in an OpenCV file: read when both are
  // lists of numbers; anything else is one error line, not OpenCV's exception.
  TempDir dir;
  const std::string head =
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
      "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\nbody_from_camera:\n";
  const auto read = [&](const std::string& extrinsic) {
    test::writeText(dir / "camera.yaml", head + extrinsic);
    return readCamera(dir / "camera.yaml");
  };
  EXPECT_EQ(read("  translation: [0, 0, 0.1]\n  quaternion: [-0.5, 0.5, -0.5, 0.5]\n")
                .body_from_camera.translation()
                .z(),
            0.1);
  EXPECT_DATA_ERROR((void)read("  translation: abc\n  quaternion: [-0.5, 0.5, -0.5, 0.5]\n"),
                    "camera.yaml", "body_from_camera.translation: expected a list of numbers");
  EXPECT_DATA_ERROR((void)read("  translation: [0, 0, 0.1]\n  quaternion: [a, b, c, d]\n"),
                    "camera.yaml", "body_from_camera.quaternion: expected a list of numbers");
  EXPECT_DATA_ERROR((void)read("  translation: [0, 0]\n  quaternion: [-0.5, 0.5, -0.5, 0.5]\n"),
                    "camera.yaml", "expected translation[3] and quaternion[4]");
}

TEST_F(CameraYamlError, QuaternionFarFromUnitLength) {
  expectError(replaced(good_, "[-0.5, 0.5, -0.5, 0.5]", "[-0.5, 0.5, -0.5, 0.7]"), ":14",
              "body_from_camera.quaternion: not of unit length");
  expectError(replaced(good_, "[-0.5, 0.5, -0.5, 0.5]", "[-0.5, 0.5, -0.5]"), ":14",
              "expected 4 numbers (x y z w)");
}

TEST_F(CameraYamlError, MalformedYaml) {
  expectError("image_width: [640\n", ":", "malformed YAML");
  expectError("- just\n- a list\n", ":1", "expected a YAML map");
}

TEST_F(CameraYamlError, DeepNestingIsRefusedBeforeAnyParserRecurses) {
  // OpenCV's FileStorage overflowed the stack on 50 000 nested brackets (a crash, not an
  // error); both formats now stop at 64 levels, naming the line.
  expectError("%YAML:1.0\n---\nx: " + std::string(50000, '['), ":3", "nesting deeper than 64");
  expectError("image_width: 640\nx: " + std::string(100, '{'), ":2", "nesting deeper than 64");
  // Brackets inside quotes and comments do not count; 64 levels are still parsed.
  test::writeText(
      dir_ / "camera.yaml",
      replaced(good_, "image_width: 640", "image_width: 640 # " + std::string(99, '[')) +
          "note: \"" + std::string(99, '{') + "\"\nx: " + std::string(64, '[') +
          std::string(64, ']') + "\n");
  EXPECT_EQ(readCamera(dir_ / "camera.yaml").width_px, 640);
}

TEST_F(CameraYamlError, DeepBlockNestingIsRefusedTooInOpenCvFiles) {
  // FileStorage also recursed without bound on block sequences ("- - - …"): yaml-cpp, with its
  // own depth bound, checks an OpenCV file before FileStorage reads it.
  expectError(
      "%YAML:1.0\n---\nx: " +
          [] {
            std::string dashes;
            for (int i = 0; i < 50000; ++i) dashes += "- ";
            return dashes;
          }() +
          "1\n",
      ":3", "malformed YAML");
}

// Both formats in one place: their head (sizes, K) and an extrinsic.
const std::string kOpenCvHead =
    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
    "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
    "  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n";
const std::string kOpenCvExtrinsic =
    "body_from_camera:\n  translation: [0, 0, 0.1]\n  quaternion: [-0.5, 0.5, -0.5, 0.5]\n";

TEST_F(CameraYamlError, AKeyGivenTwiceIsRefusedInBothFormats) {
  expectError(replaced(good_, "image_height: 480\n", "image_height: 480\nimage_width: 320\n"), ":3",
              "key given twice (image_width)");
  expectError(kOpenCvHead + "image_width: 320\n" + kOpenCvExtrinsic, ":10",
              "key given twice (image_width)");
  expectError(replaced(good_, "  rows: 3\n", "  rows: 3\n  rows: 3\n"), ":5",
              "key given twice (rows)");
}

TEST_F(CameraYamlError, OpenCvPixelCountsAreBoundedOnTheirText) {
  // FileStorage keeps the low 32 bits: 99999999999 read as 1215752191, 4294967936 as 640.
  expectError(
      replaced(kOpenCvHead, "image_width: 640", "image_width: 99999999999") + kOpenCvExtrinsic,
      ":3", "image_width: must be a positive pixel count (99999999999)");
  expectError(
      replaced(kOpenCvHead, "image_height: 480", "image_height: 4294967776") + kOpenCvExtrinsic,
      ":4", "image_height: must be a positive pixel count (4294967776)");
  expectError(replaced(kOpenCvHead, "image_width: 640", "image_width: 1000001") + kOpenCvExtrinsic,
              ":3", "must be a positive pixel count");
}

TEST_F(CameraYamlError, OpenCvMatrixShapeIsCheckedBeforeFileStorageAllocatesIt) {
  // Found by fuzzing: `rows: ;` made FileStorage allocate 48 GB for camera_matrix.
  const auto with = [&](const std::string& from, const std::string& to) {
    return replaced(kOpenCvHead, from, to) + kOpenCvExtrinsic;
  };
  expectError(with("  rows: 3\n", "  rows: ;\n"), "", "camera_matrix: expected a matrix of 1-16");
  expectError(with("  rows: 3\n", "  rows: 100000\n"), "", "expected a matrix of 1-16 rows");
  expectError(with("  cols: 3\n", "  cols: -3\n"), "", "expected a matrix of 1-16 rows");
  expectError(with("0, 0, 1]", "0, 0]"), "", "with rows × cols data");
}

TEST_F(CameraYamlError, AnOpenCvFileThatIsNotAMapIsAnError) {
  // Found by fuzzing: OpenCV's operator[] on a non-map root threw its assertion (exit 70).
  expectError("%YAML:1.0\n---\n- 1\n- 2\n", "", "expected a YAML map of camera fields");
  expectError("%YAML:1.0\n---\nplain text\n", "", "malformed OpenCV YAML");
  // Found by fuzzing: an empty key in a matrix map made FileStorage throw std::length_error.
  expectError(
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\nd: !!opencv-matrix\n   rows: 1\n"
      "   : 5\n   dt: d\n   data: [1]\n",
      "", "malformed OpenCV YAML");
}

TEST(CameraYaml, AByteOrderMarkAndTagsInCommentsAreNoObstacle) {
  TempDir dir;
  test::writeText(dir / "camera.yaml", "\xEF\xBB\xBF" + kOpenCvHead + kOpenCvExtrinsic);
  EXPECT_EQ(readCamera(dir / "camera.yaml").K(0, 0), 500);
  const std::string ros = test::validSessionFiles().camera_yaml;
  test::writeText(dir / "camera.yaml", "\xEF\xBB\xBF" + ros);
  EXPECT_EQ(readCamera(dir / "camera.yaml").width_px, 640);
  // A ROS file that mentions OpenCV's tag in a comment is still a ROS file.
  test::writeText(dir / "camera.yaml", "# converted from an !!opencv-matrix file\n" + ros);
  EXPECT_EQ(readCamera(dir / "camera.yaml").width_px, 640);
  // The OpenCV file without its %YAML header is recognised by its tag.
  test::writeText(dir / "camera.yaml",
                  kOpenCvHead.substr(kOpenCvHead.find("---")) + kOpenCvExtrinsic);
  EXPECT_EQ(readCamera(dir / "camera.yaml").K(1, 1), 500);
}

TEST(CameraYaml, SmallQuaternionDeviationIsNormalised) {
  TempDir dir;
  test::writeText(dir / "camera.yaml",
                  replaced(test::validSessionFiles().camera_yaml, "[-0.5, 0.5, -0.5, 0.5]",
                           "[-0.5001, 0.5, -0.5, 0.5]"));
  const Camera c = readCamera(dir / "camera.yaml");
  const Eigen::Matrix3d r = c.body_from_camera.rotation();
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace voxmatch::io
