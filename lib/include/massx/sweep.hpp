#pragma once
/// Parameter sweeps: a grid of scenarios, each run through one subcommand, one row per point.
///
/// Grid file (JSON):
///   base     a scenario file (path relative to the grid file) or an inline scenario object
///   command  ["optimize", "min-dv"] | ["solve-drift-stop"] | ["exchange"] |
///            ["error-budget"] or ["error-budget", "--plan", PLAN]
///   axes     [{"pointer": "/payload/mass", "values": [..]}
///             | {"pointer": P, "linspace": [lo, hi, n]} | {"pointer": P, "logspace": [lo, hi, n]}
///             | {"zip": [axis, axis, ...]}]   (zipped axes advance together; equal lengths)
///   format   "jsonl" (default) | "csv" (the header line opens shard 0 only)
/// The points are the Cartesian product of the axes, the last axis varying fastest; point i of
/// a shard I/N lies in the contiguous block [I·n/N, (I+1)·n/N).

#include "massx/commands.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace massx {

struct SweepAxis {
    std::vector<std::string> pointers;       ///< one, or several zipped
    std::vector<std::vector<double>> values; ///< values[k][j]: k-th value of pointer j
};

struct SweepGrid {
    std::string source;              ///< the grid file, for messages
    std::string base_text;           ///< the base scenario, JSON text
    std::vector<std::string> command; ///< subcommand and its arguments, as in the grid
    Invocation options;               ///< those words parsed by the command line's declarations
    bool full_rows = false;           ///< "rows": "full": each row holds the whole JSON report
    std::string identity;             ///< hash of base, command, axes, rows and format: every
                                      ///< JSONL row carries it as "grid", so --resume knows it
    std::vector<SweepAxis> axes;
    bool csv = false;
    [[nodiscard]] std::size_t size() const;
};

/// Parses a grid's command words (e.g. {"error-budget", "--plan", "min-dv"}) with the command
/// line's own subcommand declarations; throws InputError naming `source` and /command.
[[nodiscard]] Invocation parse_command(const std::vector<std::string>& words,
                                       const std::string& source);

/// Reads and validates a grid file; throws InputError naming the field.
[[nodiscard]] SweepGrid load_grid(const std::string& path);
[[nodiscard]] SweepGrid parse_grid(const std::string& text, const std::string& source,
                                   const std::string& directory);

/// Axis values of point i, in axis order (zipped pointers in their order).
[[nodiscard]] std::vector<std::pair<std::string, double>> point_values(const SweepGrid& g,
                                                                       std::size_t i);

/// One output row and how the point ended.
struct SweepRow {
    enum Status { ok, no_solution, error } status = error;
    std::string text; ///< a JSON line or a CSV line, newline included
};

/// Runs point i. A bad point gives a row with status "error" and the reason; no exception
/// escapes.
[[nodiscard]] SweepRow run_point(const SweepGrid& g, std::size_t i);

/// The CSV header line for the grid (CSV format only), newline included.
[[nodiscard]] std::string csv_header(const SweepGrid& g);

/// The index of a row written by run_point, or −1 if the line is not a complete row.
[[nodiscard]] long row_index(const std::string& line, bool csv);

struct SweepOptions {
    unsigned jobs = 1;
    std::size_t shard = 0, shards = 1; ///< this process runs block `shard` of `shards`
    bool resume = false;               ///< skip the points already in out_path
    std::string out_path;              ///< empty: standard output
    bool progress = false;             ///< a progress line on standard error
};

struct SweepSummary {
    std::size_t points = 0;  ///< in this shard
    std::size_t skipped = 0; ///< already in the output (--resume)
    std::size_t ok = 0, no_solution = 0, error = 0;
    double seconds = 0.0;
};

/// Runs the grid's points of this shard on `jobs` threads and writes their rows in index order,
/// each flushed as soon as it and all before it are done. Without --resume an existing output
/// file is refused; with it, a trailing partial line is cut and the rows present are skipped.
/// Throws InputError for bad options or an output that cannot be written.
SweepSummary run_sweep(const SweepGrid& g, const SweepOptions& o);

} // namespace massx
