#include "handkin/io/table_csv.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/model/names.h"
#include "text_input.h"

namespace handkin::io {

namespace {

std::set<std::string> make_reference_columns() {
  std::set<std::string> s;
  for (Finger f : kAllFingers) {
    for (const char* a : {"x", "y", "z"})
      s.insert(std::string(finger_name(f)) + "_tip_" + a + "_mm");
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      for (const char* a : {"flex", "abd", "pro"}) s.insert(joint_name(f, k) + "_" + a + "_deg");
      for (const char* a : {"qw", "qx", "qy", "qz"}) s.insert(segment_name(f, k) + "_" + a);
    }
  }
  for (const char* a : {"qw", "qx", "qy", "qz"}) s.insert(std::string("hand_") + a);
  for (const char* a : {"px", "py", "pz"}) s.insert(std::string("hand_") + a + "_m");
  return s;
}

}  // namespace

bool is_reference_column(const std::string& name) {
  static const std::set<std::string> columns = make_reference_columns();
  return columns.count(name) > 0;
}

struct TableCsvReader::Impl {
  std::unique_ptr<detail::LineSource> src;
  std::vector<std::string> columns;
  std::vector<std::string_view> cells;
  bool have_prev = false;
  std::int64_t last_t = 0;
  std::int64_t last_t_line = 0;
  std::unique_ptr<detail::CsvRows> rows;
  bool finished = false;

  [[noreturn]] void fail(const std::string& msg) const {
    throw_input_error(src->name(), src->line_number(), msg);
  }
  void read_header() {
    std::string_view line;
    bool terminated = false;
    if (!src->next(line, terminated))
      throw_input_error(src->name(), 0,
                        "empty file, expected a header line starting with timestamp_ns");
    const std::size_t n = detail::split_cells(line, nullptr, 0);
    std::vector<std::string_view> names(n);
    detail::split_cells(line, names.data(), n);
    if (detail::trim(names[0]) != "timestamp_ns")
      fail("first column: found '" + detail::printable(names[0]) +
           "', expected timestamp_ns (header: '" + detail::printable(line, 120) + "')");
    std::set<std::string> seen;
    for (std::size_t i = 1; i < n; ++i) {
      const std::string name(detail::trim(names[i]));
      if (name.empty())
        fail("column " + std::to_string(i + 1) + " has an empty name, expected a column name");
      if (!seen.insert(name).second) fail("column " + name + " appears twice");
      columns.push_back(name);
    }
    cells.resize(n);
    rows = std::make_unique<detail::CsvRows>(*src);
  }
  void finish() {
    if (finished) return;
    finished = true;
    if (rows) rows->finish();
  }
  bool next(std::int64_t& t_ns, std::vector<double>& values) {
    if (finished) return false;
    std::string_view line;
    if (!rows->next(cells.data(), cells.size(), line)) {
      finish();
      return false;
    }
    std::int64_t t;
    if (!detail::parse_int64(cells[0], t))
      fail("column timestamp_ns: found '" + detail::printable(cells[0]) +
           "', expected an integer number of nanoseconds");
    if (have_prev && t < last_t)
      fail("column timestamp_ns: found " + std::to_string(t) +
           ", expected >= " + std::to_string(last_t) + " (line " + std::to_string(last_t_line) +
           "): time goes backwards");
    values.resize(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string_view cell = cells[c + 1];
      if (detail::trim(cell).empty()) {
        values[c] = std::numeric_limits<double>::quiet_NaN();
      } else if (!detail::parse_double(cell, values[c])) {
        fail("column " + columns[c] + ": found '" + detail::printable(cell) +
             "', expected a finite number or an empty cell (missing value)");
      }
    }
    t_ns = t;
    have_prev = true;
    last_t = t;
    last_t_line = src->line_number();
    return true;
  }
};

TableCsvReader::TableCsvReader(const std::filesystem::path& file)
    : impl_(std::make_unique<Impl>()) {
  impl_->src = std::make_unique<detail::LineSource>(file);
  impl_->read_header();
}

TableCsvReader::TableCsvReader(std::istream& in, std::string name)
    : impl_(std::make_unique<Impl>()) {
  impl_->src = std::make_unique<detail::LineSource>(in, std::move(name));
  impl_->read_header();
}

TableCsvReader::~TableCsvReader() = default;

const std::vector<std::string>& TableCsvReader::columns() const { return impl_->columns; }

std::optional<std::size_t> TableCsvReader::column(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->columns.size(); ++i)
    if (impl_->columns[i] == name) return i;
  return std::nullopt;
}

bool TableCsvReader::next(std::int64_t& t_ns, std::vector<double>& values) {
  return impl_->next(t_ns, values);
}

std::int64_t TableCsvReader::line() const { return impl_->src->line_number(); }
const std::string& TableCsvReader::name() const { return impl_->src->name(); }

std::optional<std::size_t> Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return std::nullopt;
}

Table read_table(const std::filesystem::path& file) {
  TableCsvReader reader(file);
  return read_table(reader);
}

Table read_table(TableCsvReader& reader) {
  Table table;
  table.columns = reader.columns();
  table.data.resize(table.columns.size());
  std::int64_t t;
  std::vector<double> row;
  while (reader.next(t, row)) {
    table.t_ns.push_back(t);
    for (std::size_t c = 0; c < row.size(); ++c) table.data[c].push_back(row[c]);
  }
  return table;
}

// ---------------------------------------------------------------------------------------------

struct TableCsvWriter::Impl {
  std::unique_ptr<AtomicOutputFile> file;
  std::ostream* out = nullptr;
  std::vector<std::string> columns;
  std::vector<char> buf;
  void header() {
    *out << "timestamp_ns";
    for (const std::string& c : columns) {
      if (c.empty() || c.find_first_of(",\n\r\"") != std::string::npos)
        throw std::invalid_argument("TableCsvWriter: bad column name '" + c + "'");
      *out << ',' << c;
    }
    *out << '\n';
    buf.resize(32 * (columns.size() + 1) + 2);
  }
};

TableCsvWriter::TableCsvWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : impl_(std::make_unique<Impl>()) {
  impl_->columns = std::move(columns);
  impl_->file = std::make_unique<AtomicOutputFile>(file, detail::ends_with_gz(file));
  impl_->out = &impl_->file->stream();
  impl_->header();
}

TableCsvWriter::TableCsvWriter(std::ostream& out, std::vector<std::string> columns)
    : impl_(std::make_unique<Impl>()) {
  impl_->columns = std::move(columns);
  impl_->out = &out;
  impl_->header();
}

TableCsvWriter::~TableCsvWriter() = default;

const std::vector<std::string>& TableCsvWriter::columns() const { return impl_->columns; }

void TableCsvWriter::write(std::int64_t t_ns, const double* values) {
  char* p = impl_->buf.data();
  char* const e = p + impl_->buf.size();
  p = detail::format_int64(p, e, t_ns);
  for (std::size_t c = 0; c < impl_->columns.size(); ++c) {
    *p++ = ',';
    const double v = values[c];
    if (std::isnan(v)) continue;
    if (!std::isfinite(v))
      throw std::invalid_argument("TableCsvWriter: infinite value in column " + impl_->columns[c] +
                                  " at t_ns " + std::to_string(t_ns));
    p = detail::format_double(p, e, v);
  }
  *p++ = '\n';
  impl_->out->write(impl_->buf.data(), p - impl_->buf.data());
}

void write_table(const Table& table, const std::filesystem::path& file) {
  if (table.data.size() != table.columns.size())
    throw std::invalid_argument("write_table: " + std::to_string(table.columns.size()) +
                                " columns but " + std::to_string(table.data.size()) +
                                " data vectors");
  for (std::size_t c = 0; c < table.data.size(); ++c)
    if (table.data[c].size() != table.t_ns.size())
      throw std::invalid_argument("write_table: column " + table.columns[c] + " has " +
                                  std::to_string(table.data[c].size()) + " values for " +
                                  std::to_string(table.t_ns.size()) + " timestamps");
  TableCsvWriter w(file, table.columns);
  std::vector<double> row(table.columns.size());
  for (std::size_t i = 0; i < table.t_ns.size(); ++i) {
    for (std::size_t c = 0; c < row.size(); ++c) row[c] = table.data[c][i];
    w.write(table.t_ns[i], row.data());
  }
  w.commit();
}

void TableCsvWriter::flush() { impl_->out->flush(); }

void TableCsvWriter::commit() {
  impl_->out->flush();
  if (impl_->file) impl_->file->commit();
}

}  // namespace handkin::io
