#include "voxmatch/io/camera_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>
#include <vector>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {
namespace {

std::size_t lineOf(const YAML::Node& node) {
  return static_cast<std::size_t>(node.Mark().line + 1);
}

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

class RosReader {
 public:
  explicit RosReader(std::filesystem::path file) : file_(std::move(file)) {}

  Camera read(const YAML::Node& root) const {
    if (!root.IsMap()) throw DataError(file_, 1, "expected a YAML map of camera fields");
    Camera camera;
    camera.width_px = integer(root, "image_width");
    camera.height_px = integer(root, "image_height");
    const YAML::Node k_node = required(root, "camera_matrix");
    const std::vector<double> k = matrixData(k_node, "camera_matrix", 3, 3);
    for (int i = 0; i < 9; ++i) camera.K(i / 3, i % 3) = k[static_cast<std::size_t>(i)];
    std::size_t distortion_line = 0;
    std::string model_text = "none";
    if (const YAML::Node m = root["distortion_model"]; m && !m.IsNull()) {
      if (!m.IsScalar()) throw DataError(file_, lineOf(m), "distortion_model: expected a name");
      model_text = m.Scalar();
      distortion_line = lineOf(m);
    }
    const auto model = parseDistortionModel(model_text);
    if (!model) {
      throw DataError(file_, distortion_line,
                      "unsupported distortion_model (use plumb_bob or none)", model_text);
    }
    camera.distortion_model = *model;
    if (const YAML::Node d_node = root["distortion_coefficients"]) {
      const std::vector<double> d =
          numbers(d_node.IsMap() ? d_node["data"] : d_node, "distortion_coefficients");
      const bool all_zero = std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; });
      if (*model == DistortionModel::kPlumbBob && d.size() != 5) {
        throw DataError(file_, lineOf(d_node), "plumb_bob needs 5 distortion_coefficients",
                        describe(d_node));
      }
      if (*model == DistortionModel::kNone && !all_zero) {
        throw DataError(file_, lineOf(d_node),
                        "distortion_model none with non-zero distortion_coefficients",
                        describe(d_node));
      }
      checkShape(d_node, "distortion_coefficients", d.size());
      if (*model == DistortionModel::kPlumbBob) {
        for (std::size_t i = 0; i < 5; ++i) camera.distortion[i] = d[i];
      }
    } else if (*model == DistortionModel::kPlumbBob) {
      throw DataError(file_, distortion_line, "missing field", "distortion_coefficients");
    }
    const YAML::Node extrinsic = required(root, "body_from_camera");
    camera.body_from_camera = rigid(extrinsic);
    checkCamera(camera, file_, lineOf(k_node));
    return camera;
  }

  static void checkCamera(const Camera& camera, const std::filesystem::path& file,
                          std::size_t line) {
    try {
      camera.validate();
    } catch (const std::invalid_argument& e) {
      throw DataError(file, line, "invalid camera", e.what());
    }
  }

 private:
  YAML::Node required(const YAML::Node& parent, const std::string& key) const {
    const YAML::Node node = parent[key];
    if (!node) throw DataError(file_, lineOf(parent), "missing field", key);
    return node;
  }

  int integer(const YAML::Node& parent, const std::string& key) const {
    const YAML::Node node = required(parent, key);
    if (!node.IsScalar()) throw DataError(file_, lineOf(node), key + ": expected an integer");
    const auto value = parseInt(node.Scalar(), file_, lineOf(node), key);
    if (value <= 0 || value > 1'000'000) {
      throw DataError(file_, lineOf(node), key + ": must be a positive pixel count", node.Scalar());
    }
    return static_cast<int>(value);
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence()) throw DataError(file_, lineOf(node), what + ": expected a list");
    std::vector<double> values;
    for (const auto& item : node) {
      if (!item.IsScalar()) {
        throw DataError(file_, lineOf(item), what + ": expected a number", describe(item));
      }
      values.push_back(parseDouble(item.Scalar(), file_, lineOf(item), what));
    }
    return values;
  }

  std::vector<double> matrixData(const YAML::Node& node, const std::string& what, int rows,
                                 int cols) const {
    const YAML::Node data = node.IsMap() ? node["data"] : node;
    if (!data) throw DataError(file_, lineOf(node), what + ": missing field", "data");
    std::vector<double> values = numbers(data, what);
    if (values.size() != static_cast<std::size_t>(rows * cols)) {
      throw DataError(file_, lineOf(data),
                      what + ": expected " + std::to_string(rows * cols) + " numbers",
                      describe(data));
    }
    checkShape(node, what, values.size());
    return values;
  }

  // When a matrix node states rows and cols, they must agree with its data.
  void checkShape(const YAML::Node& node, const std::string& what, std::size_t count) const {
    if (!node.IsMap() || !node["rows"] || !node["cols"]) return;
    const auto rows = parseInt(node["rows"].Scalar(), file_, lineOf(node["rows"]), what + ".rows");
    const auto cols = parseInt(node["cols"].Scalar(), file_, lineOf(node["cols"]), what + ".cols");
    if (rows < 0 || cols < 0 || static_cast<std::size_t>(rows * cols) != count) {
      throw DataError(
          file_, lineOf(node), what + ": rows x cols does not match the number of data values",
          std::to_string(rows) + "x" + std::to_string(cols) + " vs " + std::to_string(count));
    }
  }

  Eigen::Isometry3d rigid(const YAML::Node& node) const {
    if (!node.IsMap()) {
      throw DataError(file_, lineOf(node), "body_from_camera: expected translation and quaternion");
    }
    const YAML::Node t_node = required(node, "translation");
    const YAML::Node q_node = required(node, "quaternion");
    const std::vector<double> t = numbers(t_node, "body_from_camera.translation");
    const std::vector<double> q = numbers(q_node, "body_from_camera.quaternion");
    if (t.size() != 3) {
      throw DataError(file_, lineOf(t_node), "body_from_camera.translation: expected 3 numbers",
                      describe(t_node));
    }
    if (q.size() != 4) {
      throw DataError(file_, lineOf(q_node),
                      "body_from_camera.quaternion: expected 4 numbers (x y z w)",
                      describe(q_node));
    }
    const auto rotation = quaternionFromXyzw(q[0], q[1], q[2], q[3]);
    if (!rotation) {
      throw DataError(file_, lineOf(q_node), "body_from_camera.quaternion: not of unit length",
                      describe(q_node));
    }
    return makeRigid(*rotation, Eigen::Vector3d(t[0], t[1], t[2]));
  }

  std::filesystem::path file_;
};

// The 1-based line of the top-level `key: value` line in OpenCV YAML `content` (keys at column
// 0, as FileStorage writes them) and its value's text, or {0, ""}.
std::pair<std::size_t, std::string> topLevelScalar(std::string_view content, std::string_view key) {
  std::size_t line = 1;
  for (std::size_t begin = 0; begin < content.size(); ++line) {
    const std::size_t end = std::min(content.find('\n', begin), content.size());
    std::string_view text = content.substr(begin, end - begin);
    begin = end + 1;
    if (text.substr(0, key.size()) != key) continue;
    text.remove_prefix(key.size());
    const auto colon = text.find_first_not_of(" \t");
    if (colon == std::string_view::npos || text[colon] != ':') continue;
    text.remove_prefix(colon + 1);
    text = text.substr(0, text.find('#'));
    const auto first = text.find_first_not_of(" \t\r");
    const auto last = text.find_last_not_of(" \t\r");
    if (first == std::string_view::npos) return {line, ""};
    return {line, std::string(text.substr(first, last - first + 1))};
  }
  return {0, ""};
}

// OpenCV FileStorage YAML ("%YAML:1.0", !!opencv-matrix), already checked by yaml-cpp (its
// nesting and duplicate keys): FileStorage itself recurses without bound.
Camera readOpenCvFields(const std::filesystem::path& file, const std::string& content) {
  cv::FileStorage fs;
  try {
    // From memory, FileStorage tells YAML by its header only.
    const std::string text = content.rfind("%YAML", 0) == 0 ? content : "%YAML:1.0\n" + content;
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw DataError(file, 0, "malformed OpenCV YAML", e.msg);
  }
  if (!fs.isOpened()) throw DataError(file, 0, "cannot parse OpenCV YAML");
  if (!fs.root().isMap()) throw DataError(file, 0, "expected a YAML map of camera fields");
  auto matrix = [&](const char* key) {
    cv::Mat m;
    const cv::FileNode node = fs[key];
    if (node.empty()) throw DataError(file, 0, "missing field", key);
    // FileStorage allocates rows × cols before it reads the data: check the shape first.
    if (node.isMap()) {
      const cv::FileNode rows = node["rows"];
      const cv::FileNode cols = node["cols"];
      const cv::FileNode data = node["data"];
      const bool small = rows.isInt() && cols.isInt() && static_cast<int>(rows) >= 1 &&
                         static_cast<int>(rows) <= 16 && static_cast<int>(cols) >= 1 &&
                         static_cast<int>(cols) <= 16;
      if (!small || !data.isSeq() ||
          data.size() !=
              static_cast<std::size_t>(static_cast<int>(rows) * static_cast<int>(cols))) {
        throw DataError(
            file, 0,
            std::string(key) + ": expected a matrix of 1-16 rows and cols with rows × cols data");
      }
    }
    try {
      node >> m;
    } catch (const cv::Exception& e) {
      throw DataError(file, 0, std::string(key) + ": malformed matrix", e.msg);
    }
    cv::Mat d;
    m.convertTo(d, CV_64F);
    return d;
  };
  auto integer = [&](const char* key) {
    const cv::FileNode node = fs[key];
    if (node.empty()) throw DataError(file, 0, "missing field", key);
    if (!node.isInt()) throw DataError(file, 0, std::string(key) + ": expected an integer");
    // FileStorage keeps the low 32 bits of a larger integer: the bound is checked on the text.
    const auto [line, text] = topLevelScalar(content, key);
    const std::int64_t value = line > 0 ? parseInt(text, file, line, key) : static_cast<int>(node);
    if (value <= 0 || value > 1'000'000) {
      throw DataError(file, line, std::string(key) + ": must be a positive pixel count",
                      line > 0 ? text : std::to_string(value));
    }
    return static_cast<int>(value);
  };
  Camera camera;
  camera.width_px = integer("image_width");
  camera.height_px = integer("image_height");
  const cv::Mat k = matrix("camera_matrix");
  if (k.rows != 3 || k.cols != 3) {
    throw DataError(file, 0, "camera_matrix: expected 3x3",
                    std::to_string(k.rows) + "x" + std::to_string(k.cols));
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) camera.K(r, c) = k.at<double>(r, c);
  }
  if (!fs["distortion_coefficients"].empty()) {
    const cv::Mat d = matrix("distortion_coefficients").reshape(1, 1);
    const bool all_zero = cv::countNonZero(d) == 0;
    if (!all_zero) {
      if (d.cols != 5) {
        throw DataError(file, 0, "distortion_coefficients: expected 5 (k1 k2 p1 p2 k3)",
                        std::to_string(d.cols));
      }
      camera.distortion_model = DistortionModel::kPlumbBob;
      for (int i = 0; i < 5; ++i) {
        camera.distortion[static_cast<std::size_t>(i)] = d.at<double>(0, i);
      }
    }
  }
  const cv::FileNode extrinsic = fs["body_from_camera"];
  if (extrinsic.empty()) throw DataError(file, 0, "missing field", "body_from_camera");
  if (extrinsic.isMap() && !extrinsic["translation"].empty()) {
    // A list of numbers each; anything else (a string, a map) is OpenCV's exception, made a
    // one-line error here.
    const auto numbers = [&](const char* key) {
      std::vector<double> values;
      const cv::FileNode node = extrinsic[key];
      bool numeric = node.isSeq();
      for (const cv::FileNode& v : node) numeric = numeric && (v.isReal() || v.isInt());
      if (numeric) {
        try {
          node >> values;
        } catch (const cv::Exception&) {
          numeric = false;
        }
      }
      if (!numeric) {
        throw DataError(file, 0,
                        std::string("body_from_camera.") + key + ": expected a list of numbers");
      }
      return values;
    };
    const std::vector<double> t = numbers("translation");
    const std::vector<double> q = numbers("quaternion");
    if (t.size() != 3 || q.size() != 4) {
      throw DataError(file, 0, "body_from_camera: expected translation[3] and quaternion[4]");
    }
    const auto rotation = quaternionFromXyzw(q[0], q[1], q[2], q[3]);
    if (!rotation) throw DataError(file, 0, "body_from_camera.quaternion: not of unit length");
    camera.body_from_camera = makeRigid(*rotation, Eigen::Vector3d(t[0], t[1], t[2]));
  } else {
    const cv::Mat t = matrix("body_from_camera");
    if (t.rows != 4 || t.cols != 4) {
      throw DataError(file, 0, "body_from_camera: expected a 4x4 matrix");
    }
    Eigen::Matrix<double, 3, 4> rt;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) rt(r, c) = t.at<double>(r, c);
    }
    if (!rt.allFinite()) throw DataError(file, 0, "body_from_camera: not finite");
    const Eigen::Matrix3d r = rt.leftCols<3>();
    const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
    const bool bottom_row = t.at<double>(3, 0) == 0.0 && t.at<double>(3, 1) == 0.0 &&
                            t.at<double>(3, 2) == 0.0 && t.at<double>(3, 3) == 1.0;
    if (error > 1e-3 || r.determinant() <= 0.0 || !bottom_row) {
      throw DataError(file, 0, "body_from_camera: not a rigid transform",
                      "|RtR - I| = " + formatDouble(error));
    }
    camera.body_from_camera = rigidFromMatrix3x4(rt);
  }
  RosReader::checkCamera(camera, file, 0);
  return camera;
}

std::string list(std::initializer_list<double> values) {
  std::string text = "[";
  bool first = true;
  for (const double v : values) {
    if (!first) text += ", ";
    text += formatDouble(v);
    first = false;
  }
  return text + "]";
}

// readOpenCvFields, with any exception from OpenCV's reader that its checks did not foresee
// (its assertions, a std::length_error on odd keys) made the file's error.
Camera readOpenCv(const std::filesystem::path& file, const std::string& content) {
  try {
    return readOpenCvFields(file, content);
  } catch (const DataError&) {
    throw;
  } catch (const cv::Exception& e) {
    throw DataError(file, 0, "malformed OpenCV YAML", e.msg);
  } catch (const std::exception& e) {
    throw DataError(file, 0, "malformed OpenCV YAML", e.what());
  }
}

// Whether a line of `content`, outside its comment, carries OpenCV's matrix tag.
bool hasOpenCvMatrixTag(std::string_view content) {
  for (std::size_t begin = 0; begin < content.size();) {
    const std::size_t end = std::min(content.find('\n', begin), content.size());
    std::string_view text = content.substr(begin, end - begin);
    begin = end + 1;
    for (std::size_t hash = text.find('#'); hash != std::string_view::npos;
         hash = text.find('#', hash + 1)) {
      if (hash == 0 || text[hash - 1] == ' ' || text[hash - 1] == '\t') {
        text = text.substr(0, hash);
        break;
      }
    }
    if (text.find("!!opencv-matrix") != std::string_view::npos) return true;
  }
  return false;
}

}  // namespace

Camera readCamera(const std::filesystem::path& file) {
  std::string content = readFile(file);
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);  // a UTF-8 byte-order mark
  if (const FlowNesting nesting = flowNesting(content, kMaxYamlNesting); nesting.line_past_limit) {
    throw DataError(file, nesting.line_past_limit,
                    "nesting deeper than " + std::to_string(kMaxYamlNesting) +
                        " levels of [ or {: not a camera file");
  }
  const bool opencv = content.rfind("%YAML:", 0) == 0 || hasOpenCvMatrixTag(content);
  // OpenCV's "%YAML:1.0" is not a YAML 1.2 directive: blanked (keeping the line count), the
  // rest is YAML that yaml-cpp checks first, with its bound on block nesting.
  std::string yaml = content;
  if (opencv && yaml.rfind("%YAML:", 0) == 0) {
    for (std::size_t i = 0; i < yaml.size() && yaml[i] != '\n'; ++i) yaml[i] = ' ';
  }
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw DataError(file, static_cast<std::size_t>(e.mark.line + 1), "malformed YAML", e.msg);
  }
  if (const auto duplicate = duplicateYamlKey(root)) {
    throw DataError(file, duplicate->line, "key given twice", duplicate->key);
  }
  if (opencv) return readOpenCv(file, content);
  try {
    return RosReader(file).read(root);
  } catch (const YAML::Exception& e) {
    throw DataError(file, static_cast<std::size_t>(e.mark.line + 1), "malformed camera field",
                    e.msg);
  }
}

std::string formatCamera(const Camera& camera) {
  const auto& k = camera.K;
  const auto& d = camera.distortion;
  const Eigen::Quaterniond q(camera.body_from_camera.rotation());
  const Eigen::Vector3d t = camera.body_from_camera.translation();
  std::ostringstream out;
  out << "image_width: " << camera.width_px << "\n"
      << "image_height: " << camera.height_px << "\n"
      << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: "
      << list({k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2)})
      << "\n"
      << "distortion_model: " << toString(camera.distortion_model) << "\n"
      << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: "
      << list({d[0], d[1], d[2], d[3], d[4]}) << "\n"
      << "body_from_camera:\n"
      << "  translation: " << list({t.x(), t.y(), t.z()}) << "\n"
      << "  quaternion: " << list({q.x(), q.y(), q.z(), q.w()}) << "  # x y z w\n";
  return out.str();
}

void writeCamera(const std::filesystem::path& file, const Camera& camera) {
  writeFileAtomically(file, formatCamera(camera));
}

}  // namespace voxmatch::io
