#include "robosched/sweep/results.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <queue>
#include <stdexcept>

#include "robosched/common/csv_writer.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::sweep {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

[[noreturn]] void IoFail(const std::string& path, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {}: {}", path, what, std::strerror(errno)));
}

std::uint64_t ParsePoint(const std::string& path, const std::string& line, std::uint64_t lineno) {
  const std::size_t comma = line.find(',');
  const std::string f = line.substr(0, comma);
  std::uint64_t v = 0;
  if (f.empty() || f.size() > 19 || f.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error(fmt::format("{}:{}: field 'point': expected a point index, got '{}'",
                                         path, lineno, f.substr(0, 80)));
  }
  v = std::stoull(f);
  return v;
}

/// The fields of one CSV record; a malformed record is an error naming `where`.
std::vector<std::string> Fields(const std::string& record, const std::string& where) {
  try {
    return SplitCsvRecord(record);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(fmt::format("{}: {}", where, e.what()));
  }
}

/// The fields of a header line (with or without its newline); empty if it is not CSV.
std::vector<std::string> HeaderFields(std::string header) {
  if (!header.empty() && header.back() == '\n') header.pop_back();
  try {
    return SplitCsvRecord(header);
  } catch (const std::invalid_argument&) {
    return {};
  }
}

// ---- CSV -------------------------------------------------------------------------------------

class CsvSink final : public ResultSink {
 public:
  CsvSink(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  ~CsvSink() override {
    try {
      Commit();
    } catch (...) {
    }
    ::close(fd_);
  }
  void Add(const std::string& row) override { buf_ += row; }
  void Commit() override {
    std::size_t off = 0;
    while (off < buf_.size()) {
      const ssize_t n = ::write(fd_, buf_.data() + off, buf_.size() - off);
      if (n < 0) {
        if (errno == EINTR) continue;
        IoFail(path_, "cannot write");
      }
      off += static_cast<std::size_t>(n);
    }
    if (!buf_.empty() && ::fdatasync(fd_) != 0 && errno != EINVAL) IoFail(path_, "cannot sync");
    buf_.clear();
  }

 private:
  std::string path_;
  int fd_;
  std::string buf_;
};

/// Scans an existing CSV results file: checks the header, collects the points and returns the
/// byte length of its complete lines (a partial last line is not counted).
std::uint64_t ScanCsv(const std::string& path, const std::string& header,
                      std::vector<std::uint64_t>* done, bool* has_header) {
  std::ifstream in(path, std::ios::binary);
  if (!in) IoFail(path, "cannot open");
  std::string line;
  std::uint64_t good = 0, lineno = 0;
  *has_header = false;
  bool complete = true;
  while (ReadCsvRecord(in, line, &complete)) {
    if (!complete) break;  // no newline after it: a partial line, written when the run died
    ++lineno;
    if (lineno == 1) {
      if (line + "\n" != header) {
        throw std::runtime_error(fmt::format(
            "{}:1: the header is not that of this sweep's results (expected '{}'); refusing to "
            "resume into it",
            path, header.substr(0, header.size() - 1)));
      }
      *has_header = true;
    } else {
      done->push_back(ParsePoint(path, line, lineno));
    }
    good += line.size() + 1;
  }
  return good;
}

std::string Refusal(const std::string& what) {
  return what + "; use --resume to continue or --force to overwrite";
}

std::unique_ptr<ResultSink> OpenCsv(const std::string& path, const std::string& header,
                                    OpenMode mode, std::vector<std::uint64_t>* done) {
  bool has_header = false;
  const bool resume = mode == OpenMode::kResume;
  if (mode == OpenMode::kNew && std::filesystem::exists(path)) {
    throw std::runtime_error(Refusal(fmt::format("{} already exists", path)));
  }
  if (resume && std::filesystem::exists(path)) {
    const std::uint64_t good = ScanCsv(path, header, done, &has_header);
    if (::truncate(path.c_str(), static_cast<off_t>(good)) != 0) IoFail(path, "cannot truncate");
  }
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (resume ? 0 : O_TRUNC);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) IoFail(path, "cannot open for writing");
  auto sink = std::make_unique<CsvSink>(path, fd);
  if (!has_header) {
    sink->Add(header);
    sink->Commit();
  }
  std::sort(done->begin(), done->end());
  return sink;
}

// ---- SQLite ----------------------------------------------------------------------------------

class Db {
 public:
  Db(const std::string& path, int flags) : path_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw std::runtime_error(fmt::format("{}: cannot open the database: {}", path, msg));
    }
    sqlite3_busy_timeout(db_, 10000);
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }
  void Exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw std::runtime_error(fmt::format("{}: {} (in: {})", path_, msg, sql.substr(0, 80)));
    }
  }
  sqlite3_stmt* Prepare(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) Fail("prepare");
    return st;
  }
  [[noreturn]] void Fail(const std::string& what) {
    throw std::runtime_error(fmt::format("{}: {}: {}", path_, what, sqlite3_errmsg(db_)));
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

struct Stmt {
  explicit Stmt(sqlite3_stmt* s) : st(s) {}
  ~Stmt() { sqlite3_finalize(st); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  sqlite3_stmt* st;
};

/// The column names of table `points` in `schema` ("main" or an attached database); empty
/// when there is no such table.
std::vector<std::string> TableColumns(Db& db, const std::string& schema) {
  Stmt info(db.Prepare("PRAGMA " + schema + ".table_info(points)"));
  std::vector<std::string> have;
  while (sqlite3_step(info.st) == SQLITE_ROW)
    have.push_back(reinterpret_cast<const char*>(sqlite3_column_text(info.st, 1)));
  return have;
}

/// The option axes whose columns a points table has (in OptionAxes() order); throws unless its
/// other columns are `sweep` and Columns(), in order. `where` names the table in the message.
std::vector<const OptionAxis*> OptionsOfTable(const std::vector<std::string>& have,
                                              const std::string& where) {
  std::vector<const OptionAxis*> options;
  for (const OptionAxis& a : OptionAxes()) {
    if (std::find(have.begin(), have.end(), a.name) != have.end()) options.push_back(&a);
  }
  std::vector<std::string> rest, want = {"sweep"};
  for (const auto& h : have) {
    const bool option = std::any_of(options.begin(), options.end(),
                                    [&h](const OptionAxis* a) { return h == a->name; });
    if (!option) rest.push_back(h);
  }
  for (const auto& c : Columns()) want.push_back(c.name);
  if (rest != want) {
    throw std::runtime_error(fmt::format(
        "{}: table 'points' has columns ({}), expected ({}) and any of the option columns; use "
        "another database file",
        where, fmt::join(have, ", "), fmt::join(want, ", ")));
  }
  return options;
}

/// Creates the schema if missing: sweeps(id, name, file) and points(sweep, <columns>) keyed
/// by (sweep, point), with one index per parameter column. An existing table gains the option
/// columns of `columns` it lacks (NULL in the rows of the sweeps that do not name them).
void EnsureSchema(Db& db, const std::vector<Column>& columns) {
  db.Exec("CREATE TABLE IF NOT EXISTS sweeps(id TEXT PRIMARY KEY, name TEXT, file TEXT)");
  std::string cols = "sweep TEXT NOT NULL";
  for (const auto& c : columns) cols += fmt::format(", {} {}", c.name, c.sql_type);
  db.Exec(fmt::format(
      "CREATE TABLE IF NOT EXISTS points({}, PRIMARY KEY(sweep, point)) WITHOUT ROWID", cols));
  // The columns of an existing table must be ours.
  const std::vector<std::string> have = TableColumns(db, "main");
  OptionsOfTable(have, db.path());
  for (const auto& c : columns) {
    if (std::find(have.begin(), have.end(), c.name) == have.end())
      db.Exec(fmt::format("ALTER TABLE points ADD COLUMN {} {}", c.name, c.sql_type));
  }
  for (const auto& c : columns) {
    if (!c.parameter || std::string(c.name) == "point") continue;
    db.Exec(fmt::format("CREATE INDEX IF NOT EXISTS points_{0} ON points(sweep, {0})", c.name));
  }
}

/// "sweep, point, ...": the columns of a points table in the order of a CSV header (option
/// columns after `seed`, whatever order they were added in).
std::string SelectList(Db& db, const std::string& schema) {
  const std::vector<Column> columns =
      ColumnsWith(OptionsOfTable(TableColumns(db, schema), db.path()));
  std::string list = "sweep";
  for (const auto& c : columns) list += fmt::format(", {}", c.name);
  return list;
}

class SqliteSink final : public ResultSink {
 public:
  SqliteSink(std::unique_ptr<Db> db, std::string sweep, const std::vector<Column>& columns)
      : db_(std::move(db)), sweep_(sweep) {
    std::string names = "sweep", values = "?";
    for (const auto& c : columns) {
      names += fmt::format(",{}", c.name);
      values += ",?";
    }
    insert_ = db_->Prepare(fmt::format("INSERT INTO points({}) VALUES({})", names, values));
  }
  ~SqliteSink() override {
    try {
      Commit();
    } catch (...) {
    }
    sqlite3_finalize(insert_);
  }
  void Add(const std::string& row) override {
    if (!in_txn_) {
      db_->Exec("BEGIN IMMEDIATE");
      in_txn_ = true;
    }
    std::string line = row;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    const std::vector<std::string> f = SplitCsvRecord(line);
    sqlite3_bind_text(insert_, 1, sweep_.c_str(), -1, SQLITE_TRANSIENT);
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int k = static_cast<int>(i) + 2;
      if (f[i].empty()) {
        sqlite3_bind_null(insert_, k);
      } else {
        sqlite3_bind_text(insert_, k, f[i].c_str(), static_cast<int>(f[i].size()),
                          SQLITE_TRANSIENT);
      }
    }
    if (sqlite3_step(insert_) != SQLITE_DONE) db_->Fail("cannot insert point " + f.front());
    sqlite3_reset(insert_);
    sqlite3_clear_bindings(insert_);
  }
  void Commit() override {
    if (!in_txn_) return;
    db_->Exec("COMMIT");
    in_txn_ = false;
  }

 private:
  std::unique_ptr<Db> db_;
  std::string sweep_;
  sqlite3_stmt* insert_ = nullptr;
  bool in_txn_ = false;
};

std::unique_ptr<ResultSink> OpenSqlite(const std::string& path, const SweepIdentity& sweep,
                                       const std::vector<Column>& columns, OpenMode mode,
                                       std::vector<std::uint64_t>* done,
                                       const std::function<bool(std::uint64_t)>& selected) {
  auto db = std::make_unique<Db>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db->Exec("PRAGMA journal_mode=WAL");
  db->Exec("PRAGMA synchronous=NORMAL");
  EnsureSchema(*db, columns);
  {
    Stmt ins(db->Prepare("INSERT OR IGNORE INTO sweeps VALUES(?, ?, ?)"));
    sqlite3_bind_text(ins.st, 1, sweep.id.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins.st, 2, sweep.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins.st, 3, sweep.text.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(ins.st) != SQLITE_DONE) db->Fail("cannot record the sweep");
  }
  Stmt sel(db->Prepare("SELECT point FROM points WHERE sweep = ? ORDER BY point"));
  sqlite3_bind_text(sel.st, 1, sweep.id.c_str(), -1, SQLITE_TRANSIENT);
  while (sqlite3_step(sel.st) == SQLITE_ROW)
    done->push_back(static_cast<std::uint64_t>(sqlite3_column_int64(sel.st, 0)));
  if (mode == OpenMode::kResume)
    return std::make_unique<SqliteSink>(std::move(db), sweep.id, columns);
  const auto is_selected = [&](std::uint64_t p) { return !selected || selected(p); };
  const std::uint64_t clash =
      static_cast<std::uint64_t>(std::count_if(done->begin(), done->end(), is_selected));
  if (clash > 0 && mode == OpenMode::kNew) {
    throw std::runtime_error(Refusal(fmt::format(
        "{} already holds {} of the selected points of sweep {}", path, clash, sweep.id)));
  }
  if (clash > 0) {  // kOverwrite: this sweep's selected points go, in one transaction.
    Stmt del(db->Prepare("DELETE FROM points WHERE sweep = ? AND point = ?"));
    db->Exec("BEGIN IMMEDIATE");
    for (std::uint64_t p : *done) {
      if (!is_selected(p)) continue;
      sqlite3_bind_text(del.st, 1, sweep.id.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(del.st, 2, static_cast<sqlite3_int64>(p));
      if (sqlite3_step(del.st) != SQLITE_DONE) db->Fail(fmt::format("cannot delete point {}", p));
      sqlite3_reset(del.st);
    }
    db->Exec("COMMIT");
    done->erase(std::remove_if(done->begin(), done->end(), is_selected), done->end());
  }
  return std::make_unique<SqliteSink>(std::move(db), sweep.id, columns);
}

void ReadSqlite(
    const std::string& path, const std::string& sweep_filter,
    const std::function<void(const std::vector<std::string>&)>& on_header,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_row) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  Db db(path, SQLITE_OPEN_READONLY);
  const std::string list = SelectList(db, "main");
  Stmt st(db.Prepare(
      sweep_filter.empty()
          ? fmt::format("SELECT {} FROM points ORDER BY sweep, point", list)
          : fmt::format("SELECT {} FROM points WHERE sweep = ? ORDER BY sweep, point", list)));
  if (!sweep_filter.empty())
    sqlite3_bind_text(st.st, 1, sweep_filter.c_str(), -1, SQLITE_TRANSIENT);
  const int n = sqlite3_column_count(st.st);
  std::vector<std::string> fields(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) fields[static_cast<std::size_t>(i)] = sqlite3_column_name(st.st, i);
  on_header(fields);
  int rc;
  std::uint64_t row = 0;
  while ((rc = sqlite3_step(st.st)) == SQLITE_ROW) {
    ++row;
    for (int i = 0; i < n; ++i) {
      std::string& f = fields[static_cast<std::size_t>(i)];
      if (sqlite3_column_type(st.st, i) == SQLITE_FLOAT) {
        f = fmt::format("{}", sqlite3_column_double(st.st, i));  // 20, as CSV writes it
      } else {
        const unsigned char* t = sqlite3_column_text(st.st, i);
        f = t ? reinterpret_cast<const char*>(t) : "";
      }
    }
    on_row(fields, fmt::format("{}: row {}", path, row));
  }
  if (rc != SQLITE_DONE) db.Fail("cannot read the points");
}

}  // namespace

SweepIdentity IdentityOf(const Sweep& sweep) {
  return {sweep.id(), sweep.name(), sweep.text(), sweep.csv_header()};
}

ResultFormat FormatOf(const std::string& path) {
  if (EndsWith(path, ".csv")) return ResultFormat::kCsv;
  if (EndsWith(path, ".sqlite")) return ResultFormat::kSqlite;
  throw std::runtime_error(
      fmt::format("'{}': results must end in .csv (CSV) or .sqlite (SQLite database)", path));
}

std::unique_ptr<ResultSink> OpenResults(const std::string& path, const SweepIdentity& sweep,
                                        OpenMode mode, std::vector<std::uint64_t>* done,
                                        const std::function<bool(std::uint64_t)>& selected) {
  done->clear();
  const std::string header = sweep.header.empty() ? CsvHeader() : sweep.header;
  if (FormatOf(path) == ResultFormat::kCsv) return OpenCsv(path, header, mode, done);
  std::vector<Column> columns = ColumnsOfHeader(HeaderFields(header));
  if (columns.empty()) throw std::runtime_error(path + ": not the header of sweep results");
  return OpenSqlite(path, sweep, columns, mode, done, selected);
}

void ReadResults(
    const std::string& path, const std::string& sweep_filter,
    const std::function<void(const std::vector<std::string>&)>& on_header,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_row) {
  if (FormatOf(path) == ResultFormat::kSqlite) {
    ReadSqlite(path, sweep_filter, on_header, on_row);
    return;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::size_t columns = 0;
  std::uint64_t lineno = 0;
  bool complete = true;
  while (ReadCsvRecord(in, line, &complete)) {
    if (!complete) break;  // partial last line
    ++lineno;
    const std::string where = fmt::format("{}:{}", path, lineno);
    const std::vector<std::string> f = Fields(line, where);
    if (lineno == 1) {
      columns = f.size();
      on_header(f);
      continue;
    }
    if (f.size() != columns) {
      throw std::runtime_error(
          fmt::format("{}: {} fields, the header has {} columns", where, f.size(), columns));
    }
    on_row(f, where);
  }
  if (lineno == 0) throw std::runtime_error(path + ": empty results file (no header)");
}

void ReadResults(const std::string& path, const std::string& sweep_filter,
                 const std::function<void(const std::vector<std::string>&)>& on_header,
                 const std::function<void(const std::vector<std::string>&)>& on_row) {
  ReadResults(path, sweep_filter, on_header,
              [&on_row](const std::vector<std::string>& f, const std::string&) { on_row(f); });
}

void CheckRow(const std::vector<std::string>& fields, const std::string& where) {
  CheckRow(fields, where, Columns());
}

void CheckRow(const std::vector<std::string>& fields, const std::string& where,
              const std::vector<Column>& columns) {
  if (fields.size() != columns.size()) {
    const std::string header = CsvHeader(columns);
    throw std::runtime_error(fmt::format("{}: {} fields, sweep results have {} columns ({})", where,
                                         fields.size(), columns.size(),
                                         header.substr(0, header.size() - 1)));
  }
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& f = fields[i];
    const std::string type = columns[i].sql_type;
    if (f.empty() || type == "TEXT") continue;
    bool ok = false;
    if (type == "INTEGER") {
      const std::size_t digits = f[0] == '-' ? 1 : 0;
      ok = f.size() > digits && f.size() <= 19 &&
           f.find_first_not_of("0123456789", digits) == std::string::npos;
    } else {
      char* end = nullptr;
      std::strtod(f.c_str(), &end);
      ok = end == f.c_str() + f.size();
    }
    if (!ok) {
      throw std::runtime_error(fmt::format("{}: field '{}': expected {}, got '{}'", where,
                                           columns[i].name,
                                           type == "INTEGER" ? "an integer" : "a number",
                                           f.size() > 80 ? f.substr(0, 77) + "..." : f));
    }
  }
}

std::uint64_t MergeResults(const std::vector<std::string>& inputs, const std::string& output,
                           bool overwrite) {
  const ResultFormat fmt_out = FormatOf(output);
  for (const auto& in : inputs) {
    if (FormatOf(in) != fmt_out)
      throw std::runtime_error(fmt::format("'{}' and '{}' have different formats", in, output));
    if (std::filesystem::exists(output) && std::filesystem::equivalent(in, output))
      throw std::runtime_error(fmt::format("'{}' is both an input and the output", in));
  }
  if (!overwrite && std::filesystem::exists(output))
    throw std::runtime_error(fmt::format("{} already exists; use --force to overwrite", output));
  std::uint64_t rows = 0;
  if (fmt_out == ResultFormat::kSqlite) {
    std::filesystem::remove(output);
    Db db(output, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    EnsureSchema(db, Columns());
    for (const auto& in : inputs) {
      if (!std::filesystem::exists(in)) throw std::runtime_error(in + ": no such file");
      std::string quoted;
      for (char c : in) quoted += c == '\'' ? std::string("''") : std::string(1, c);
      db.Exec("ATTACH DATABASE '" + quoted + "' AS src");
      // The input's option columns join the output's table (the rows of the others: NULL).
      EnsureSchema(db, ColumnsWith(OptionsOfTable(TableColumns(db, "src"), in)));
      const std::string list = SelectList(db, "src");
      db.Exec("BEGIN");
      db.Exec("INSERT OR IGNORE INTO main.sweeps SELECT * FROM src.sweeps");
      try {
        db.Exec(
            fmt::format("INSERT INTO main.points({0}) SELECT {0} FROM src.points ORDER BY "
                        "sweep, point",
                        list));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(
            fmt::format("{}: cannot merge (a point present twice?): {}", in, e.what()));
      }
      rows += static_cast<std::uint64_t>(sqlite3_changes(db.get()));
      db.Exec("COMMIT");
      db.Exec("DETACH DATABASE src");
    }
    return rows;
  }
  // CSV: a k-way merge of files that are each in point order.
  struct Input {
    std::string path;
    std::ifstream in;
    std::string line;
    std::uint64_t point = 0, lineno = 1;
  };
  std::vector<std::unique_ptr<Input>> ins;
  std::vector<Column> columns;
  std::string first_header;
  for (const auto& path : inputs) {
    auto in = std::make_unique<Input>();
    in->path = path;
    in->in.open(path, std::ios::binary);
    if (!in->in) IoFail(path, "cannot open");
    std::string header;
    if (!std::getline(in->in, header) ||
        (columns.empty() && (columns = ColumnsOfHeader(HeaderFields(header))).empty()))
      throw std::runtime_error(fmt::format("{}:1: not a sweep results file (header)", path));
    if (first_header.empty()) first_header = header;
    if (header != first_header) {
      throw std::runtime_error(fmt::format("{}:1: the header differs from that of {} ('{}')", path,
                                           inputs.front(), first_header));
    }
    ins.push_back(std::move(in));
  }
  auto advance = [&columns](Input& in) {
    bool complete = true;
    if (!ReadCsvRecord(in.in, in.line, &complete)) return false;
    ++in.lineno;
    if (!complete) {
      throw std::runtime_error(
          fmt::format("{}:{}: partial last line (the run was interrupted; resume it first)",
                      in.path, in.lineno));
    }
    const std::string where = fmt::format("{}:{}", in.path, in.lineno);
    CheckRow(Fields(in.line, where), where, columns);
    const std::uint64_t p = ParsePoint(in.path, in.line, in.lineno);
    if (in.lineno > 2 && p <= in.point) {
      throw std::runtime_error(fmt::format("{}:{}: point {} out of order", in.path, in.lineno, p));
    }
    in.point = p;
    return true;
  };
  auto later = [&ins](std::size_t a, std::size_t b) { return ins[a]->point > ins[b]->point; };
  std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> heap(later);
  for (std::size_t i = 0; i < ins.size(); ++i) {
    if (advance(*ins[i])) heap.push(i);
  }
  const std::string tmp = output + ".merging";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) IoFail(tmp, "cannot open for writing");
    out << first_header << '\n';
    bool any = false;
    std::uint64_t last = 0;
    while (!heap.empty()) {
      const std::size_t i = heap.top();
      heap.pop();
      Input& in = *ins[i];
      if (any && in.point == last) {
        throw std::runtime_error(
            fmt::format("point {} is in more than one input ({}:{})", last, in.path, in.lineno));
      }
      any = true;
      last = in.point;
      out << in.line << '\n';
      ++rows;
      if (advance(in)) heap.push(i);
    }
    out.flush();
    if (!out) IoFail(tmp, "cannot write");
  }
  std::filesystem::rename(tmp, output);
  return rows;
}

}  // namespace robosched::sweep
