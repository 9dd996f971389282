#include "massx/sweep.hpp"

#include "massx/commands.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include <unistd.h>
#include <fstream>
#include <sstream>

namespace massx {

using json = nlohmann::ordered_json;

namespace {

/// Numbers in CSV fields and messages: the shortest text that reads back to the same double
/// (as nlohmann::json writes them in JSONL), so 0.2 is "0.2" in both formats.
std::string num(double v) { return fmt::format("{}", v); }

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& what) {
    throw InputError(source + ": " + path + ": " + what);
}

double number(const json& v, const std::string& source, const std::string& path) {
    if (!v.is_number()) fail(source, path, "must be a number, got " + v.dump());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(source, path, "must be finite");
    return d;
}

constexpr std::size_t max_points = 100000000;

SweepAxis parse_axis(const json& a, const std::string& source, const std::string& path) {
    if (!a.is_object()) fail(source, path, "must be an object");
    SweepAxis ax;
    if (a.contains("zip")) {
        if (a.size() != 1) fail(source, path, "a zip axis has only the key \"zip\"");
        const json& z = a["zip"];
        if (!z.is_array() || z.size() < 2) fail(source, path + "/zip", "must list at least 2 axes");
        for (std::size_t k = 0; k < z.size(); ++k) {
            const SweepAxis sub = parse_axis(z[k], source, path + "/zip/" + std::to_string(k));
            if (sub.pointers.size() != 1)
                fail(source, path + "/zip/" + std::to_string(k), "zip axes cannot nest");
            if (k > 0 && sub.values.size() != ax.values.size())
                fail(source, path + "/zip/" + std::to_string(k),
                     "zipped axes must have equal lengths (" + std::to_string(sub.values.size()) +
                         " vs " + std::to_string(ax.values.size()) + ")");
            ax.pointers.push_back(sub.pointers[0]);
            if (k == 0) ax.values.assign(sub.values.size(), {});
            for (std::size_t j = 0; j < sub.values.size(); ++j) ax.values[j].push_back(sub.values[j][0]);
        }
        return ax;
    }
    for (const auto& [key, value] : a.items()) {
        if (key == "pointer" || key == "values" || key == "linspace" || key == "logspace") continue;
        std::string at = path;
        at.append("/").append(key);
        fail(source, at, "unknown key; an axis has \"pointer\" and one of \"values\", "
                         "\"linspace\", \"logspace\" (or \"zip\")");
    }
    if (!a.contains("pointer") || !a["pointer"].is_string())
        fail(source, path + "/pointer", "required: a JSON pointer into the scenario, e.g. \"/payload/mass\"");
    const std::string ptr = a["pointer"].get<std::string>();
    try {
        (void)json::json_pointer(ptr);
    } catch (const json::exception&) {
        fail(source, path + "/pointer", "not a JSON pointer: \"" + ptr + "\"");
    }
    if (ptr.empty()) fail(source, path + "/pointer", "must point into the scenario, not at its root");
    ax.pointers.push_back(ptr);
    const int kinds = int(a.contains("values")) + int(a.contains("linspace")) + int(a.contains("logspace"));
    if (kinds != 1) fail(source, path, "give exactly one of \"values\", \"linspace\", \"logspace\"");
    if (a.contains("values")) {
        const json& v = a["values"];
        if (!v.is_array() || v.empty()) fail(source, path + "/values", "must be a non-empty array of numbers");
        for (std::size_t j = 0; j < v.size(); ++j)
            ax.values.push_back({number(v[j], source, path + "/values/" + std::to_string(j))});
    } else {
        const bool log = a.contains("logspace");
        const std::string key = log ? "logspace" : "linspace";
        const json& v = a[key];
        if (!v.is_array() || v.size() != 3) fail(source, path + "/" + key, "must be [lo, hi, n]");
        const double lo = number(v[0], source, path + "/" + key + "/0");
        const double hi = number(v[1], source, path + "/" + key + "/1");
        const double n = number(v[2], source, path + "/" + key + "/2");
        if (!(n >= 1) || std::floor(n) != n || n > 1e7)
            fail(source, path + "/" + key + "/2", "n must be an integer in [1, 1e7], got " + num(n));
        if (log && !(lo > 0 && hi > 0)) fail(source, path + "/" + key, "logspace needs lo, hi > 0");
        const auto count = static_cast<std::size_t>(n);
        for (std::size_t j = 0; j < count; ++j) {
            const double f = count == 1 ? 0.0 : static_cast<double>(j) / static_cast<double>(count - 1);
            const double x = log ? std::exp(std::log(lo) + f * (std::log(hi) - std::log(lo)))
                                 : lo + f * (hi - lo);
            ax.values.push_back({j + 1 == count ? hi : x});
        }
    }
    return ax;
}

} // namespace

namespace {

/// The JSON pointers of the numeric fields of a document, for suggestions.
void numeric_leaves(const json& j, const std::string& at, std::vector<std::string>& out) {
    if (j.is_number()) {
        out.push_back(at);
    } else if (j.is_object()) {
        for (const auto& [k, v] : j.items()) numeric_leaves(v, fmt::format("{}/{}", at, k), out);
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i) numeric_leaves(j[i], at + "/" + std::to_string(i), out);
    }
}

/// Every axis pointer names a number of the base scenario, or a field that the base leaves
/// out but whose object is there (e.g. /errors/samples when the base has an errors block).
/// Otherwise the grid is refused before any point runs.
void resolve_axes(const SweepGrid& g, const std::string& source) {
    const json base = json::parse(g.base_text);
    std::vector<std::string> leaves;
    numeric_leaves(base, "", leaves);
    const std::vector<std::string_view> names(leaves.begin(), leaves.end());
    for (std::size_t k = 0; k < g.axes.size(); ++k) {
        for (std::size_t j = 0; j < g.axes[k].pointers.size(); ++j) {
            const std::string& p = g.axes[k].pointers[j];
            const std::string at = "/axes/" + std::to_string(k) +
                                   (g.axes[k].pointers.size() > 1 ? "/zip/" + std::to_string(j) : "") +
                                   "/pointer";
            const json::json_pointer ptr(p);
            if (base.contains(ptr)) {
                if (!base.at(ptr).is_number())
                    fail(source, at, p + ": the base scenario has a " +
                                         std::string(base.at(ptr).type_name()) + " there, not a number");
                continue;
            }
            const json::json_pointer parent = ptr.parent_pointer();
            if (base.contains(parent) && base.at(parent).is_object()) {
                json doc = base;
                doc[ptr] = g.axes[k].values.front()[j];
                try {
                    (void)parse_scenario(doc.dump(), "the base with " + p);
                } catch (const InputError& e) {
                    const std::string what = e.what();
                    if (what.find("unknown key") != std::string::npos)
                        fail(source, at, fmt::format("{} is not a scenario field: {}", p, what));
                }
                continue;
            }
            std::string msg = p + ": no such field in the base scenario (to sweep an optional "
                                  "field, give it in the base)";
            if (auto near = nearest_name(p, names)) msg += "; did you mean \"" + *near + "\"?";
            fail(source, at, msg);
        }
    }
}

/// FNV-1a, 64 bits, of what makes the rows: base, command, axes, row kind and format.
std::string grid_identity(const SweepGrid& g) {
    json axes = json::array();
    for (const auto& a : g.axes) axes.push_back({{"pointers", a.pointers}, {"values", a.values}});
    const std::string key = json{{"base", json::parse(g.base_text)}, {"command", g.command},
                                 {"axes", axes}, {"rows", g.full_rows ? "full" : "summary"},
                                 {"csv", g.csv}}
                                .dump();
    std::uint64_t h = 14695981039346656037ull;
    for (const unsigned char c : key) {
        h ^= c;
        h *= 1099511628211ull;
    }
    return fmt::format("{:016x}", h);
}

} // namespace

Invocation parse_command(const std::vector<std::string>& words, const std::string& source) {
    Invocation o;
    try {
        // the command line's own declarations; Monte Carlo threads default to 1 (the sweep runs
        // points in parallel, and the numbers do not depend on the thread count)
        o = parse_command_words(words, 1, "(each point's scenario)");
    } catch (const UsageError& e) {
        fail(source, "/command", std::string("not a massx command: ") + e.what());
    }
    const CommonOptions& c = o.args->common;
    if (c.json || c.csv || !c.trajectory.empty() || !c.oem.empty())
        fail(source, "/command",
             "--json, --csv, --trajectory and --oem do not apply to a sweep (rows are JSON or CSV by "
             "\"format\"; trajectories come from the subcommand itself)");
    // every point answers in JSON
    o.args->common.json = true;
    return o;
}

std::size_t SweepGrid::size() const {
    std::size_t n = 1;
    for (const auto& a : axes) n *= a.values.size();
    return axes.empty() ? 1 : n;
}

SweepGrid parse_grid(const std::string& text, const std::string& source, const std::string& dir) {
    json g;
    try {
        g = json::parse(text);
    } catch (const json::exception& e) {
        throw InputError(source + ": malformed JSON: " + e.what());
    }
    if (!g.is_object()) fail(source, "/", "must be an object");
    for (const auto& [key, value] : g.items())
        if (key != "base" && key != "command" && key != "axes" && key != "format" &&
            key != "description" && key != "rows")
            fail(source, "/" + key, "unknown key; a grid has base, command, axes, format, rows, description");
    SweepGrid out;
    out.source = source;
    if (!g.contains("base")) fail(source, "/base", "required: a scenario file or an inline scenario");
    if (g["base"].is_string()) {
        std::string path = g["base"].get<std::string>();
        if (!path.empty() && path[0] != '/' && !dir.empty()) path = dir + "/" + path;
        std::ifstream in(path, std::ios::binary);
        if (!in) fail(source, "/base", "cannot open the scenario file " + path);
        std::ostringstream buf;
        buf << in.rdbuf();
        out.base_text = buf.str();
    } else if (g["base"].is_object()) {
        out.base_text = g["base"].dump();
    } else {
        fail(source, "/base", "must be a file name or a scenario object");
    }
    (void)parse_scenario(out.base_text, source + " (base)"); // the base itself must be valid

    if (!g.contains("command") || !g["command"].is_array() || g["command"].empty())
        fail(source, "/command", "required: e.g. [\"optimize\", \"min-dv\"]");
    for (const auto& c : g["command"]) {
        if (!c.is_string()) fail(source, "/command", "must be an array of strings");
        out.command.push_back(c.get<std::string>());
    }
    out.options = parse_command(out.command, source);
    if (g.contains("axes")) {
        if (!g["axes"].is_array()) fail(source, "/axes", "must be an array");
        for (std::size_t k = 0; k < g["axes"].size(); ++k)
            out.axes.push_back(parse_axis(g["axes"][k], source, "/axes/" + std::to_string(k)));
        double n = 1;
        for (const auto& a : out.axes) n *= static_cast<double>(a.values.size());
        if (n > static_cast<double>(max_points))
            fail(source, "/axes", num(n) + " points is more than " + num(max_points));
    }
    if (g.contains("rows")) {
        const json& r = g["rows"];
        if (!r.is_string() || (r != "summary" && r != "full"))
            fail(source, "/rows", "\"summary\" (default: the results columns) or \"full\" (the "
                                  "whole JSON report of each point)");
        out.full_rows = r == "full";
    }
    if (g.contains("format")) {
        const json& f = g["format"];
        if (!f.is_string() || (f != "jsonl" && f != "csv")) fail(source, "/format", "\"jsonl\" or \"csv\"");
        out.csv = f == "csv";
    }
    resolve_axes(out, source);
    out.identity = grid_identity(out);
    return out;
}

SweepGrid load_grid(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the grid file");
    std::ostringstream buf;
    buf << in.rdbuf();
    const auto slash = path.find_last_of('/');
    return parse_grid(buf.str(), path, slash == std::string::npos ? "" : path.substr(0, slash));
}

std::vector<std::pair<std::string, double>> point_values(const SweepGrid& g, std::size_t i) {
    std::vector<std::pair<std::string, double>> out;
    std::vector<std::size_t> idx(g.axes.size());
    for (std::size_t k = g.axes.size(); k-- > 0;) {
        idx[k] = i % g.axes[k].values.size();
        i /= g.axes[k].values.size();
    }
    for (std::size_t k = 0; k < g.axes.size(); ++k)
        for (std::size_t j = 0; j < g.axes[k].pointers.size(); ++j)
            out.emplace_back(g.axes[k].pointers[j], g.axes[k].values[idx[k]][j]);
    return out;
}

namespace {

std::vector<std::string> result_keys(const SweepGrid& g) {
    std::vector<std::string> k;
    for (const SweepColumn& c : g.options.command->columns) k.emplace_back(c.name);
    return k;
}

/// Runs the grid's command on one scenario through the command layer, as the CLI would.
void compute(const SweepGrid& g, const Scenario& sc, json& row) {
    const Outcome o = run_command(g.options, sc);
    if (!o.answered) {
        row["status"] = "no_solution";
        row["reason"] = o.reason;
    } else {
        row["status"] = "ok";
    }
    if (g.full_rows) {
        row["output"] = o.json;
        return;
    }
    if (o.answered) {
        json r = json::object();
        for (const SweepColumn& c : g.options.command->columns) {
            const json::json_pointer jp{std::string(c.pointer)};
            if (o.json.contains(jp)) r[std::string(c.name)] = o.json.at(jp);
        }
        row["results"] = std::move(r);
    }
    // as in the CLI's JSON, without the message (the CSV keeps its columns)
    if (!o.warnings.empty()) {
        json ws = json::array();
        for (const Warning& w : o.warnings)
            ws.push_back({{"quantity", w.quantity}, {"value", w.value}, {"threshold", w.threshold}});
        row["warnings"] = std::move(ws);
    }
}

std::string csv_field(const json& v) {
    if (v.is_null()) return "";
    if (v.is_number()) return num(v.get<double>());
    std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\n") != std::string::npos) {
        std::string q = "\"";
        for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
        return q + "\"";
    }
    return s;
}

} // namespace

std::string csv_header(const SweepGrid& g) {
    std::string h = "index";
    // (appended piecewise: GCC 12 warns falsely on "," + std::string)
    for (const auto& [p, v] : point_values(g, 0)) {
        h += ',';
        h += csv_field(json(p));
    }
    h += ",status,reason";
    for (const auto& k : result_keys(g)) {
        h += ',';
        h += k;
    }
    h += '\n';
    return h;
}

SweepRow run_point(const SweepGrid& g, std::size_t i) {
    json row;
    row["index"] = i;
    json values = json::object();
    const auto pv = point_values(g, i);
    for (const auto& [p, v] : pv) values[p] = v;
    row["values"] = values;
    if (!g.csv) row["grid"] = g.identity;
    try {
        json doc = json::parse(g.base_text);
        for (const auto& [p, v] : pv) doc[json::json_pointer(p)] = v; // resolved by parse_grid
        const Scenario sc = parse_scenario(doc.dump(), "point " + std::to_string(i));
        compute(g, sc, row);
    } catch (const std::exception& e) {
        row["status"] = "error";
        row["reason"] = e.what();
    }
    SweepRow out;
    const std::string status = row["status"].get<std::string>();
    out.status = status == "ok" ? SweepRow::ok : status == "no_solution" ? SweepRow::no_solution
                                                                          : SweepRow::error;
    if (!g.csv) {
        out.text = row.dump() + "\n";
        return out;
    }
    std::string line = std::to_string(i);
    auto field = [&](const std::string& f) {
        line += ',';
        line += f;
    };
    for (const auto& [p, v] : pv) field(num(v));
    field(csv_field(row["status"]));
    field(csv_field(row.contains("reason") ? row["reason"] : json()));
    for (const auto& k : result_keys(g))
        field(csv_field(row.contains("results") && row["results"].contains(k) ? row["results"][k] : json()));
    line += '\n';
    out.text = std::move(line);
    return out;
}

long row_index(const std::string& line, bool csv) {
    if (line.empty()) return -1;
    if (csv) {
        const auto comma = line.find(',');
        if (comma == std::string::npos || comma == 0) return -1;
        const std::string head = line.substr(0, comma);
        if (head.find_first_not_of("0123456789") != std::string::npos) return -1;
        return std::stol(head);
    }
    try {
        const json j = json::parse(line);
        return j.contains("index") && j["index"].is_number_unsigned() ? j["index"].get<long>() : -1;
    } catch (const json::exception&) {
        return -1;
    }
}

namespace {

/// Why an existing output line is not row `want` of this grid ("" when it is).
std::string row_mismatch(const SweepGrid& g, const std::string& line, std::size_t want) {
    const long idx = row_index(line, g.csv);
    if (idx < 0) return "not a massx sweep row (\"" + line.substr(0, 60) + "\")";
    if (static_cast<std::size_t>(idx) != want)
        return fmt::format("row index {} where index {} was due", idx, want);
    if (want >= g.size()) return fmt::format("index {} is beyond the grid's {} points", want, g.size());
    const auto pv = point_values(g, want);
    if (g.csv) {
        std::string expect = std::to_string(want);
        for (const auto& [p, v] : pv) expect += "," + num(v);
        if (line.rfind(expect + ",", 0) != 0) return "its axis values are not this grid's point " + std::to_string(want);
        return {};
    }
    const json j = json::parse(line);
    json values = json::object();
    for (const auto& [p, v] : pv) values[p] = v;
    if (!j.contains("values") || j["values"] != values)
        return "its axis values are not this grid's point " + std::to_string(want);
    if (!j.contains("grid") || j["grid"] != g.identity)
        return "it comes from another grid (\"grid\": " + (j.contains("grid") ? j["grid"].dump() : "none") +
               ", this one is \"" + g.identity + "\")";
    return {};
}

} // namespace

SweepSummary run_sweep(const SweepGrid& g, const SweepOptions& o) {
    if (o.shards == 0 || o.shard >= o.shards)
        throw InputError("--shard: I/N needs 0 <= I < N, got " + std::to_string(o.shard) + "/" +
                         std::to_string(o.shards));
    if (o.jobs == 0 || o.jobs > 256) throw InputError("--jobs: must be in [1, 256]");
    if (o.resume && o.out_path.empty()) throw InputError("--resume: needs --out FILE");
    const std::size_t n = g.size();
    const std::size_t lo = n * o.shard / o.shards, hi = n * (o.shard + 1) / o.shards;
    SweepSummary sum;
    sum.points = hi - lo;

    // The output, and what it already holds.
    std::set<std::size_t> done;
    // CSV: the header opens shard 0 only, so that the shards concatenate to the whole sweep
    bool need_header = g.csv && o.shard == 0;
    std::FILE* out = stdout;
    if (!o.out_path.empty()) {
        namespace fs = std::filesystem;
        std::error_code ec;
        const bool exists = fs::exists(o.out_path, ec);
        if (exists && !o.resume)
            throw InputError(o.out_path + ": exists; use --resume to continue it, or remove it");
        if (exists) {
            std::ifstream in(o.out_path, std::ios::binary);
            std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            const auto last_nl = text.rfind('\n');
            const std::size_t keep = last_nl == std::string::npos ? 0 : last_nl + 1;
            std::size_t pos = 0, line_no = 0;
            const std::string header = g.csv ? csv_header(g) : std::string();
            while (pos < keep) {
                const auto nl = text.find('\n', pos);
                const std::string line = text.substr(pos, nl - pos);
                ++line_no;
                if (g.csv && pos == 0 && line.rfind("index,", 0) == 0) {
                    if (o.shard != 0 || line + "\n" != header)
                        throw InputError(fmt::format("{}: line 1: its CSV header is not this grid's "
                                                     "(\"{}\"); not resuming", o.out_path, line.substr(0, 80)));
                    need_header = false;
                } else {
                    // rows are written in index order: the file holds the first rows of the shard
                    const std::size_t want = lo + done.size();
                    const std::string why = row_mismatch(g, line, want);
                    if (!why.empty())
                        throw InputError(fmt::format("{}: line {}: {}; it is not this grid's output "
                                                     "(or not from this shard): not resuming",
                                                     o.out_path, line_no, why));
                    done.insert(want);
                }
                pos = nl + 1;
            }
            if (keep < text.size()) fs::resize_file(o.out_path, keep, ec); // cut a partial row
            if (ec) throw InputError(o.out_path + ": cannot cut its partial last line");
            if (keep == 0) need_header = g.csv && o.shard == 0;
        }
        out = std::fopen(o.out_path.c_str(), "ab");
        if (!out) throw InputError(o.out_path + ": cannot write here");
    }
    std::vector<std::size_t> todo;
    for (std::size_t i = lo; i < hi; ++i)
        if (!done.count(i)) todo.push_back(i);
    sum.skipped = sum.points - todo.size();
    if (need_header) {
        const std::string h = csv_header(g);
        std::fwrite(h.data(), 1, h.size(), out);
        std::fflush(out);
    }

    // Workers fill slots; this thread writes them in order.
    std::vector<SweepRow> rows(todo.size());
    std::vector<char> ready(todo.size(), 0);
    std::mutex m;
    std::condition_variable cv;
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (;;) {
            const std::size_t k = next.fetch_add(1);
            if (k >= todo.size()) return;
            SweepRow r = run_point(g, todo[k]);
            {
                std::lock_guard<std::mutex> lock(m);
                rows[k] = std::move(r);
                ready[k] = 1;
            }
            cv.notify_one();
        }
    };
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    const unsigned jobs = std::min<std::size_t>(o.jobs, std::max<std::size_t>(1, todo.size()));
    for (unsigned j = 0; j < jobs; ++j) pool.emplace_back(work);
    auto last_progress = t0;
    bool write_failed = false;
    for (std::size_t k = 0; k < todo.size(); ++k) {
        SweepRow r;
        {
            std::unique_lock<std::mutex> lock(m);
            cv.wait(lock, [&] { return ready[k] != 0; });
            r = std::move(rows[k]);
            rows[k] = SweepRow{};
        }
        if (!write_failed && (std::fwrite(r.text.data(), 1, r.text.size(), out) != r.text.size() ||
                              std::fflush(out) != 0))
            write_failed = true;
        switch (r.status) {
        case SweepRow::ok: ++sum.ok; break;
        case SweepRow::no_solution: ++sum.no_solution; break;
        case SweepRow::error: ++sum.error; break;
        }
        const auto now = std::chrono::steady_clock::now();
        if (o.progress && (now - last_progress > std::chrono::milliseconds(200) || k + 1 == todo.size())) {
            last_progress = now;
            const double el = std::chrono::duration<double>(now - t0).count();
            const double rate = (k + 1) / std::max(el, 1e-9);
            std::fprintf(stderr, "\rsweep: %zu/%zu (%.1f%%), %.0f points/s, %.0f s left   ", k + 1,
                         todo.size(), 100.0 * (k + 1) / todo.size(), rate, (todo.size() - k - 1) / rate);
            if (k + 1 == todo.size()) std::fprintf(stderr, "\n");
        }
    }
    for (auto& t : pool) t.join();
    sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (out != stdout && std::fclose(out) != 0) write_failed = true;
    if (write_failed) throw std::runtime_error("sweep: writing the output failed");
    return sum;
}

} // namespace massx
