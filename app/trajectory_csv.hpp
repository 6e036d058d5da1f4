// The trajectory CSV of `loopsim simulate` (README.md, "Output: the trajectory
// CSV"): t, q_a*, qd_a*, tau_a*, per body .x .y .z .vx .vy .vz .wx .wy .wz,
// platform .qw .qx .qy .qz, closure_pos, closure_vel, energy, then closure_rot,
// work; with the ODE world (--compare-ode) then the same body columns prefixed
// ode., ode.closure_pos, ode.energy, dev_pos, dev_rot.
//
// Rows are formatted into a buffer and written with write(2) whenever it holds
// kBuffer bytes (no flush per row), so every write is checked and a failure
// is known to the byte: WriteError names the file and the row it stopped at
// (rows before it are complete on disk, that one is partial or missing), e.g.
// "out.csv: write failed at row 1234 (t = 1.233 s): No space left on device".
// Rows are numbered from 1 (the t = 0 row) after the header. After a failure
// the writer is dead: further calls do nothing (the error was thrown once).
//
// The file must be a regular file (or nothing): it is locked (flock) before
// it is truncated, so a second writer of the same file is refused naming the
// first one's pid (sim/io/output_file.hpp). A row with a non-finite cell is never
// written: write() throws SimulationError "FILE: t = X s: diverged: column
// 'NAME' is not finite" and the rows before it stay.
#pragma once

#include <string>
#include <vector>

#include "sim/model/snapshot.hpp"

namespace loopsim {

class TrajectoryCsv {
 public:
  static constexpr std::size_t kBuffer = 64 * 1024;

  // Throws InputError if the file cannot be opened or is locked (`flag` prefixes the message).
  TrajectoryCsv(const std::string& path, int n_actuated, const std::vector<std::string>& body_names,
                bool with_ode = false, const std::string& flag = "");
  // Writes what is buffered and closes; never throws (call close() to see failures).
  ~TrajectoryCsv();
  TrajectoryCsv(const TrajectoryCsv&) = delete;
  TrajectoryCsv& operator=(const TrajectoryCsv&) = delete;

  // ode: required with_ode; throws WriteError, or SimulationError for a non-finite cell
  void write(const Snapshot& s, const Snapshot* ode = nullptr);
  void flush();  // writes the buffered rows to the file; throws WriteError
  void close();  // flush, then close(2) checked; throws WriteError
  const std::string& path() const { return path_; }
  long rows() const { return rows_; }  // data rows handed to write()
  bool failed() const { return failed_; }

 private:
  void cell(double v);
  void end_row(double t);
  void write_out();  // the buffer to the file, or WriteError

  std::string path_;
  int fd_ = -1;
  int n_ = 0;
  std::size_t n_bodies_ = 0;
  bool with_ode_ = false;
  bool failed_ = false;
  std::string buf_;
  std::vector<std::string> columns_;  // the header's names
  std::size_t col_ = 0;               // the cell being written
  long bad_col_ = -1;                 // the row's first non-finite cell
  // rows in the buffer: where each ends, and its time (to name the row a failure hits)
  std::vector<std::size_t> row_end_;
  std::vector<double> row_t_;
  long rows_ = 0;           // rows handed to write()
  long rows_on_disk_ = 0;   // rows completely written to the file
};

}  // namespace loopsim
