#include "voxmatch/mining/mining_options.hpp"

#include <algorithm>
#include <sstream>

#include "voxmatch/core/error.hpp"

namespace voxmatch::mining {
namespace {

const std::vector<std::string>& methods() {
  static const std::vector<std::string> names = {"polygon", "voxel"};
  return names;
}

const io::OptionSchema<MiningOptions>& methodSchema() {
  static const io::OptionSchema<MiningOptions> schema = [] {
    io::OptionSpec<MiningOptions> method;
    method.key = "method";
    method.flag = "method";
    method.type = io::OptionType::kChoice;
    method.doc = "polygon (the paper's floor-polygon baseline) or voxel (3D)";
    method.choices = methods();
    method.range = {0.0, static_cast<double>(methods().size() - 1)};
    method.get = [](const MiningOptions& o) {
      const auto it = std::find(methods().begin(), methods().end(), o.method);
      return it == methods().end() ? -1.0 : static_cast<double>(it - methods().begin());
    };
    method.set = [](MiningOptions& o, double v) { o.method = methods()[static_cast<int>(v)]; };
    return io::OptionSchema<MiningOptions>{method};
  }();
  return schema;
}

}  // namespace

void MiningOptions::validate() const {
  if (method == "polygon") {
    polygon.validate();
  } else if (method == "voxel") {
    voxel.validate();
  } else {
    throw OptionError("method", "must be polygon or voxel", method);
  }
}

double MiningOptions::maxDepth() const {
  return method == "voxel" ? voxel.max_depth_m : polygon.max_depth_m;
}

std::unique_ptr<Miner> MiningOptions::makeMiner() const {
  validate();
  if (method == "voxel") return std::make_unique<VoxelMiner>(voxel);
  return std::make_unique<PolygonMiner>(polygon);
}

io::OptionTable miningOptionTable(MiningOptions& options) {
  io::OptionTable table;
  table.add("", methodSchema(), options);
  table.add("polygon", polygonMinerOptionSchema(), options.polygon);
  table.add("voxel", voxelMinerOptionSchema(), options.voxel);
  return table;
}

std::string miningManifest(const MiningOptions& options) {
  MiningOptions copy = options;
  const io::OptionTable table = miningOptionTable(copy);
  std::ostringstream out;
  out << "# Written by voxmatch mine beside its outputs: the options that produced them (a valid\n"
         "# --config for voxmatch mine).\n"
      << table.manifest("");
  out << copy.method << ":\n";
  std::istringstream lines(table.manifest(copy.method));
  for (std::string line; std::getline(lines, line);) out << "  " << line << "\n";
  return out.str();
}

MiningOptions readMiningManifest(const std::filesystem::path& file) {
  MiningOptions options;
  io::OptionTable table = miningOptionTable(options);
  table.readYaml(file);
  table.validateNamingTheFile([&] { options.validate(); });
  return options;
}

}  // namespace voxmatch::mining
