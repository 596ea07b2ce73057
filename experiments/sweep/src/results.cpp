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
std::uint64_t ScanCsv(const std::string& path, std::vector<std::uint64_t>* done, bool* has_header) {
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
      if (line + "\n" != CsvHeader()) {
        throw std::runtime_error(fmt::format(
            "{}:1: the header is not that of sweep results (expected '{}'); refusing to resume "
            "into it",
            path, CsvHeader().substr(0, CsvHeader().size() - 1)));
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

std::unique_ptr<ResultSink> OpenCsv(const std::string& path, OpenMode mode,
                                    std::vector<std::uint64_t>* done) {
  bool has_header = false;
  const bool resume = mode == OpenMode::kResume;
  if (mode == OpenMode::kNew && std::filesystem::exists(path)) {
    throw std::runtime_error(Refusal(fmt::format("{} already exists", path)));
  }
  if (resume && std::filesystem::exists(path)) {
    const std::uint64_t good = ScanCsv(path, done, &has_header);
    if (::truncate(path.c_str(), static_cast<off_t>(good)) != 0) IoFail(path, "cannot truncate");
  }
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (resume ? 0 : O_TRUNC);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) IoFail(path, "cannot open for writing");
  auto sink = std::make_unique<CsvSink>(path, fd);
  if (!has_header) {
    sink->Add(CsvHeader());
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

/// Creates the schema if missing: sweeps(id, name, file) and points(sweep, <Columns()>) keyed
/// by (sweep, point), with one index per parameter column.
void EnsureSchema(Db& db) {
  db.Exec("CREATE TABLE IF NOT EXISTS sweeps(id TEXT PRIMARY KEY, name TEXT, file TEXT)");
  std::string cols = "sweep TEXT NOT NULL";
  for (const auto& c : Columns()) cols += fmt::format(", {} {}", c.name, c.sql_type);
  db.Exec(fmt::format(
      "CREATE TABLE IF NOT EXISTS points({}, PRIMARY KEY(sweep, point)) WITHOUT ROWID", cols));
  for (const auto& c : Columns()) {
    if (!c.parameter || std::string(c.name) == "point") continue;
    db.Exec(fmt::format("CREATE INDEX IF NOT EXISTS points_{0} ON points(sweep, {0})", c.name));
  }
  // The columns of an existing table must be ours.
  Stmt info(db.Prepare("PRAGMA table_info(points)"));
  std::vector<std::string> have;
  while (sqlite3_step(info.st) == SQLITE_ROW)
    have.push_back(reinterpret_cast<const char*>(sqlite3_column_text(info.st, 1)));
  std::vector<std::string> want = {"sweep"};
  for (const auto& c : Columns()) want.push_back(c.name);
  if (have != want) {
    throw std::runtime_error(
        fmt::format("{}: table 'points' has columns ({}), expected ({}); use another database file",
                    db.path(), fmt::join(have, ", "), fmt::join(want, ", ")));
  }
}

class SqliteSink final : public ResultSink {
 public:
  SqliteSink(std::unique_ptr<Db> db, std::string sweep) : db_(std::move(db)), sweep_(sweep) {
    std::string q = "INSERT INTO points VALUES(?";
    for (std::size_t i = 0; i < Columns().size(); ++i) q += ",?";
    insert_ = db_->Prepare(q + ")");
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
                                       OpenMode mode, std::vector<std::uint64_t>* done,
                                       const std::function<bool(std::uint64_t)>& selected) {
  auto db = std::make_unique<Db>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db->Exec("PRAGMA journal_mode=WAL");
  db->Exec("PRAGMA synchronous=NORMAL");
  EnsureSchema(*db);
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
  if (mode == OpenMode::kResume) return std::make_unique<SqliteSink>(std::move(db), sweep.id);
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
  return std::make_unique<SqliteSink>(std::move(db), sweep.id);
}

void ReadSqlite(
    const std::string& path, const std::string& sweep_filter,
    const std::function<void(const std::vector<std::string>&)>& on_header,
    const std::function<void(const std::vector<std::string>&, const std::string&)>& on_row) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  Db db(path, SQLITE_OPEN_READONLY);
  Stmt st(db.Prepare(sweep_filter.empty()
                         ? "SELECT * FROM points ORDER BY sweep, point"
                         : "SELECT * FROM points WHERE sweep = ? ORDER BY sweep, point"));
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
  if (FormatOf(path) == ResultFormat::kCsv) return OpenCsv(path, mode, done);
  return OpenSqlite(path, sweep, mode, done, selected);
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
  const auto& columns = Columns();
  if (fields.size() != columns.size()) {
    throw std::runtime_error(fmt::format("{}: {} fields, sweep results have {} columns ({})", where,
                                         fields.size(), columns.size(),
                                         CsvHeader().substr(0, CsvHeader().size() - 1)));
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
    EnsureSchema(db);
    for (const auto& in : inputs) {
      if (!std::filesystem::exists(in)) throw std::runtime_error(in + ": no such file");
      std::string quoted;
      for (char c : in) quoted += c == '\'' ? std::string("''") : std::string(1, c);
      db.Exec("ATTACH DATABASE '" + quoted + "' AS src");
      db.Exec("BEGIN");
      db.Exec("INSERT OR IGNORE INTO main.sweeps SELECT * FROM src.sweeps");
      try {
        db.Exec("INSERT INTO main.points SELECT * FROM src.points ORDER BY sweep, point");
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
  for (const auto& path : inputs) {
    auto in = std::make_unique<Input>();
    in->path = path;
    in->in.open(path, std::ios::binary);
    if (!in->in) IoFail(path, "cannot open");
    std::string header;
    if (!std::getline(in->in, header) || header + "\n" != CsvHeader())
      throw std::runtime_error(fmt::format("{}:1: not a sweep results file (header)", path));
    ins.push_back(std::move(in));
  }
  auto advance = [](Input& in) {
    bool complete = true;
    if (!ReadCsvRecord(in.in, in.line, &complete)) return false;
    ++in.lineno;
    if (!complete) {
      throw std::runtime_error(
          fmt::format("{}:{}: partial last line (the run was interrupted; resume it first)",
                      in.path, in.lineno));
    }
    const std::string where = fmt::format("{}:{}", in.path, in.lineno);
    CheckRow(Fields(in.line, where), where);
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
    out << CsvHeader();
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
