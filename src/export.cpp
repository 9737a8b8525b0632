#include "supercav/export.hpp"

#include "supercav/number_text.hpp"
#include "supercav/output.hpp"
#include "supercav/quantities.hpp"
#include "supercav/version.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace supercav {

static_assert(std::endian::native == std::endian::little, "the MAT writer writes the host's byte order as little-endian");

ExportFormat parse_export_format(std::string_view text) {
  if (text == "csv") return ExportFormat::csv;
  if (text == "mat") return ExportFormat::mat;
  if (text == "hdf5") return ExportFormat::hdf5;
  throw InputError("--format", std::string(text), "expected csv, mat or hdf5");
}

ExportNode::ExportNode(Value value, Children children) : value(std::move(value)), children(std::move(children)) {}

ExportNode& ExportNode::child(std::string_view name) {
  for (auto& [key, node] : children) {
    if (key == name) return node;
  }
  return children.emplace_back(std::string(name), ExportNode{}).second;
}

namespace {

template <class T>
ExportNode::Value export_value(const T& v) {
  if constexpr (std::is_same_v<T, bool>) return v;
  else if constexpr (std::is_integral_v<T>) return static_cast<std::int64_t>(v);
  else if constexpr (std::is_floating_point_v<T>) return static_cast<double>(v);
  else return std::string(v);
}

ExportNode leaf(ExportNode::Value value) { return ExportNode{std::move(value), {}}; }

}  // namespace

ExportNode run_tree(const Scenario& scenario, const SimulationResult& result) {
  ExportNode root;
  root.child("name") = leaf(scenario.name);
  // What flew; a Python function's run says so here, where the scenario's type would not.
  root.child("controller") = leaf(scenario.controller.type);
  ExportNode& trajectory = root.child("trajectory");
  for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
    trajectory.child(trajectory_columns[c]) = leaf(result.trajectory.columns[c]);
  }
  ExportNode& episodes = root.child("planing_episodes");
  std::array<std::vector<double>, 3> episode_columns;
  for (const PlaningEpisode& episode : result.planing_episodes) {
    episode_columns[0].push_back(episode.start);
    episode_columns[1].push_back(episode.end);
    episode_columns[2].push_back(static_cast<double>(episode.mode));
  }
  episodes.child("start") = leaf(std::move(episode_columns[0]));
  episodes.child("end") = leaf(std::move(episode_columns[1]));
  episodes.child("mode") = leaf(std::move(episode_columns[2]));
  ExportNode& metrics = root.child("metrics");
  for_each_metric(result.metrics, [&](std::string_view name, const auto& value) {
    if (is_unset_event_time(result.metrics, name)) metrics.child(name) = leaf(std::numeric_limits<double>::quiet_NaN());
    else metrics.child(name) = leaf(export_value(value));
  });
  ExportNode& tree = root.child("scenario");
  for (const std::string& key : scenario_keys()) {
    const std::optional<FieldValue> value = get_field(scenario, key);
    if (!value) continue;
    ExportNode* node = &tree;
    std::string_view rest = key;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      node = &node->child(rest.substr(0, dot));
      rest.remove_prefix(dot + 1);
    }
    node->child(rest) = leaf(std::visit([](const auto& v) { return export_value(v); }, *value));
  }
  root.child("scenario_toml") = leaf(to_toml(scenario));
  ExportNode& units = root.child("units");
  for (const Quantity& q : trajectory_quantities) units.child("trajectory").child(q.name) = leaf(std::string(q.unit));
  for (const Quantity& q : metric_quantities) units.child("metrics").child(q.name) = leaf(std::string(q.unit));
  root.child("supercav_version") = leaf(std::string(version()));
  return root;
}

// ---- MAT-file level 5 (MathWorks, "MAT-File Format", level 5 section) --------------

namespace {

enum MatType : std::uint32_t { mi_int8 = 1, mi_uint8 = 2, mi_uint16 = 4, mi_int32 = 5, mi_uint32 = 6,
                               mi_double = 9, mi_int64 = 12, mi_matrix = 14 };
enum MatClass : std::uint32_t { mx_cell = 1, mx_struct = 2, mx_char = 4, mx_double = 6, mx_uint8 = 9, mx_int64 = 14 };
constexpr std::uint32_t logical_flag = 0x0200;
constexpr std::uint32_t field_name_length = 32;  // 31 characters and the terminating zero

template <class T>
void append_raw(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A data element: type, byte count, the data, padding to 8 bytes.
std::string element(std::uint32_t type, const void* data, std::size_t bytes) {
  std::string out;
  append_raw(out, type);
  append_raw(out, static_cast<std::uint32_t>(bytes));
  out.append(static_cast<const char*>(data), bytes);
  out.append((8 - bytes % 8) % 8, '\0');
  return out;
}

// Text as UTF-16 code units, as MATLAB stores char arrays.
std::vector<std::uint16_t> utf16(std::string_view text) {
  std::vector<std::uint16_t> units;
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    const int length = byte < 0x80 ? 1 : byte >> 5 == 0x6 ? 2 : byte >> 4 == 0xe ? 3 : byte >> 3 == 0x1e ? 4 : 1;
    std::uint32_t code = length == 1 ? byte : byte & (0x7f >> length);
    for (int k = 1; k < length && i + k < text.size(); ++k) code = code << 6 | (text[i + k] & 0x3f);
    i += length;
    if (code < 0x10000) {
      units.push_back(static_cast<std::uint16_t>(code));
    } else {
      code -= 0x10000;
      units.push_back(static_cast<std::uint16_t>(0xd800 + (code >> 10)));
      units.push_back(static_cast<std::uint16_t>(0xdc00 + (code & 0x3ff)));
    }
  }
  return units;
}

std::string matrix(std::string_view name, const ExportNode& node);

std::string matrix_header(std::uint32_t flags_and_class, std::int32_t rows, std::int32_t columns, std::string_view name) {
  const std::uint32_t flags[2] = {flags_and_class, 0};
  const std::int32_t dims[2] = {rows, columns};
  return element(mi_uint32, flags, sizeof flags) + element(mi_int32, dims, sizeof dims) +
         element(mi_int8, name.data(), name.size());
}

std::string struct_body(std::string_view name, const ExportNode& node) {
  std::string body = matrix_header(mx_struct, 1, 1, name);
  // The field name length in the small data element format (bytes << 16 | type), which Octave requires.
  append_raw(body, std::uint32_t{sizeof field_name_length << 16 | mi_int32});
  append_raw(body, field_name_length);
  std::string names(node.children.size() * field_name_length, '\0');
  for (std::size_t i = 0; i < node.children.size(); ++i) {
    const std::string& field = node.children[i].first;
    if (field.size() >= field_name_length) {
      throw std::invalid_argument(fmt::format("mat: field name '{}' is longer than 31 characters", field));
    }
    names.replace(i * field_name_length, field.size(), field);
  }
  body += element(mi_int8, names.data(), names.size());
  for (const auto& [field, child] : node.children) body += matrix("", child);
  return body;
}

std::string matrix(std::string_view name, const ExportNode& node) {
  const std::string body = std::visit(
      [&](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return struct_body(name, node);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          return matrix_header(mx_double, static_cast<std::int32_t>(v.size()), 1, name) +
                 element(mi_double, v.data(), v.size() * sizeof(double));
        } else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) {
          return matrix_header(mx_int64, static_cast<std::int32_t>(v.size()), 1, name) +
                 element(mi_int64, v.data(), v.size() * sizeof(std::int64_t));
        } else if constexpr (std::is_same_v<T, std::vector<bool>>) {
          const std::vector<std::uint8_t> bytes(v.begin(), v.end());
          return matrix_header(mx_uint8 | logical_flag, static_cast<std::int32_t>(v.size()), 1, name) +
                 element(mi_uint8, bytes.data(), bytes.size());
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          std::string cells = matrix_header(mx_cell, static_cast<std::int32_t>(v.size()), 1, name);
          for (const std::string& text : v) cells += matrix("", ExportNode{text, {}});
          return cells;
        } else if constexpr (std::is_same_v<T, double>) {
          return matrix_header(mx_double, 1, 1, name) + element(mi_double, &v, sizeof v);
        } else if constexpr (std::is_same_v<T, bool>) {
          const std::uint8_t byte = v ? 1 : 0;
          return matrix_header(mx_uint8 | logical_flag, 1, 1, name) + element(mi_uint8, &byte, 1);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          return matrix_header(mx_int64, 1, 1, name) + element(mi_int64, &v, sizeof v);
        } else {
          const std::vector<std::uint16_t> units = utf16(v);
          const auto length = static_cast<std::int32_t>(units.size());
          return matrix_header(mx_char, length ? 1 : 0, length, name) +
                 element(mi_uint16, units.data(), units.size() * sizeof(std::uint16_t));
        }
      },
      node.value);
  return element(mi_matrix, body.data(), body.size());
}

}  // namespace

std::string mat_file(const ExportNode& root) {
  std::string text = fmt::format("MATLAB 5.0 MAT-file, Platform: supercav, Created by: supercav {}", version());
  text.resize(116, ' ');
  std::string out = text;
  out.append(8, '\0');             // no subsystem data
  append_raw(out, std::uint16_t{0x0100});  // version
  out += "IM";                     // 'MI' as a little-endian 16-bit value
  for (const auto& [name, node] : root.children) out += matrix(name, node);
  return out;
}

// ---- HDF5 ----------------------------------------------------------------------------

namespace {

// Closes an HDF5 identifier on scope exit with the matching H5*close.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), std::string_view what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error(fmt::format("hdf5: cannot create {}", what));
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close_(id_); }
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t status, std::string_view what) {
  if (status < 0) throw std::runtime_error(fmt::format("hdf5: cannot write {}", what));
}

void write_dataset(hid_t parent, const std::string& name, hid_t type, hid_t space, const void* data) {
  const Handle set(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
                   name);
  check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
}

// h5py's boolean: an int8 enum FALSE = 0, TRUE = 1.
hid_t bool_type(const std::string& name) {
  const hid_t type = H5Tenum_create(H5T_NATIVE_INT8);
  const std::int8_t no = 0, yes = 1;
  if (type < 0 || H5Tenum_insert(type, "FALSE", &no) < 0 || H5Tenum_insert(type, "TRUE", &yes) < 0) {
    if (type >= 0) H5Tclose(type);
    throw std::runtime_error(fmt::format("hdf5: cannot create {}", name));
  }
  return type;
}

// Variable-length UTF-8 text.
hid_t text_type(const std::string& name) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  if (type < 0 || H5Tset_size(type, H5T_VARIABLE) < 0 || H5Tset_cset(type, H5T_CSET_UTF8) < 0) {
    if (type >= 0) H5Tclose(type);
    throw std::runtime_error(fmt::format("hdf5: cannot create {}", name));
  }
  return type;
}

// A scalar dataset (rows = nullopt) or a column of `rows` values.
void write_values(hid_t parent, const std::string& name, hid_t type, std::optional<hsize_t> rows, const void* data) {
  const Handle space(rows ? H5Screate_simple(1, &*rows, nullptr) : H5Screate(H5S_SCALAR), H5Sclose, name);
  write_dataset(parent, name, type, space, data);
}

// `group_creation` keeps every group's members in the order they were written
// (trajectory columns as in trajectory.csv, results/ as in results.csv), which
// readers such as h5py list them in; the top level stays in name order.
void write_node(hid_t parent, const std::string& name, const ExportNode& node, hid_t group_creation) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          const Handle group(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, group_creation, H5P_DEFAULT), H5Gclose,
                             name);
          for (const auto& [child_name, child] : node.children) write_node(group, child_name, child, group_creation);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          write_values(parent, name, H5T_NATIVE_DOUBLE, v.size(), v.data());
        } else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) {
          write_values(parent, name, H5T_NATIVE_INT64, v.size(), v.data());
        } else if constexpr (std::is_same_v<T, std::vector<bool>>) {
          const Handle type(bool_type(name), H5Tclose, name);
          const std::vector<std::int8_t> bytes(v.begin(), v.end());
          write_values(parent, name, type, v.size(), bytes.data());
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          const Handle type(text_type(name), H5Tclose, name);
          std::vector<const char*> texts;
          for (const std::string& text : v) texts.push_back(text.c_str());
          write_values(parent, name, type, v.size(), texts.data());
        } else if constexpr (std::is_same_v<T, double>) {
          write_values(parent, name, H5T_NATIVE_DOUBLE, std::nullopt, &v);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          write_values(parent, name, H5T_NATIVE_INT64, std::nullopt, &v);
        } else if constexpr (std::is_same_v<T, bool>) {
          const Handle type(bool_type(name), H5Tclose, name);
          const std::int8_t value = v ? 1 : 0;
          write_values(parent, name, type, std::nullopt, &value);
        } else {
          const Handle type(text_type(name), H5Tclose, name);
          const char* text = v.c_str();
          write_values(parent, name, type, std::nullopt, &text);
        }
      },
      node.value);
}

}  // namespace

std::string hdf5_file(const ExportNode& root) {
  const Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access list");
  check(H5Pset_fapl_core(access, 1 << 20, /*backing_store=*/0), "in-memory file");
  const Handle group_creation(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "group creation list");
  check(H5Pset_link_creation_order(group_creation, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "group creation order");
  std::string image;
  {
    const Handle file(H5Fcreate("supercav-export.h5", H5F_ACC_TRUNC, H5P_DEFAULT, access), H5Fclose, "file");
    for (const auto& [name, node] : root.children) write_node(file, name, node, group_creation);
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "file");
    const ssize_t size = H5Fget_file_image(file, nullptr, 0);
    if (size < 0) throw std::runtime_error("hdf5: cannot read back the file image");
    image.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(file, image.data(), image.size()) != size) {
      throw std::runtime_error("hdf5: cannot read back the file image");
    }
  }
  return image;
}

std::vector<std::pair<std::string, std::string>> run_files(const Scenario& scenario, const SimulationResult& result,
                                                           ExportFormat format) {
  switch (format) {
    case ExportFormat::csv:
      return {{"planing_episodes.csv", planing_episodes_csv(result.planing_episodes)},
              {"metrics.json", json_text(metrics_json(result.metrics)) + "\n"},
              {"scenario.toml", to_toml(scenario)}};
    case ExportFormat::mat:
      return {{"run.mat", mat_file(run_tree(scenario, result))}, {"scenario.toml", to_toml(scenario)}};
    case ExportFormat::hdf5:
      return {{"run.h5", hdf5_file(run_tree(scenario, result))}, {"scenario.toml", to_toml(scenario)}};
  }
  throw std::logic_error("run_files: unknown format");
}

}  // namespace supercav
