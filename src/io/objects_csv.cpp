#include "voxmatch/io/objects_csv.hpp"

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {

std::map<ObjectId, ObjectTruth> readObjectsCsv(const std::filesystem::path& file) {
  const CsvTable table = CsvTable::read(file);
  const std::size_t c_id = table.column("object_id");
  const std::size_t c_label = table.column("label");
  const std::size_t c_x = table.column("x");
  const std::size_t c_y = table.column("y");
  const std::size_t c_z = table.column("z");
  const std::size_t c_height = table.column("height");
  std::map<ObjectId, ObjectTruth> objects;
  for (const auto& row : table.rows()) {
    const ObjectId id(parseInt(row.fields[c_id], file, row.line, "object_id"));
    if (id.value() < 0) throw DataError(file, row.line, "object_id must be >= 0", row.fields[c_id]);
    ObjectTruth truth;
    truth.label = row.fields[c_label];
    const double height = parseDouble(row.fields[c_height], file, row.line, "height");
    if (height < 0.0) {
      throw DataError(file, row.line, "height must be >= 0", row.fields[c_height]);
    }
    truth.center = {parseDouble(row.fields[c_x], file, row.line, "x"),
                    parseDouble(row.fields[c_y], file, row.line, "y"),
                    parseDouble(row.fields[c_z], file, row.line, "z") + 0.5 * height};
    if (!objects.emplace(id, std::move(truth)).second) {
      throw DataError(file, row.line, "duplicate object_id", row.fields[c_id]);
    }
  }
  return objects;
}

}  // namespace voxmatch::io
