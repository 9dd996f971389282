#include "massx/sweep.hpp"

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

std::string num(double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
}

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
        if (key != "base" && key != "command" && key != "axes" && key != "format" && key != "description")
            fail(source, "/" + key, "unknown key; a grid has base, command, axes, format, description");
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
    const std::string& sub = out.command[0];
    const auto& cmd = out.command;
    const bool ok_cmd =
        (sub == "optimize" && cmd.size() == 2 && parse_objective(cmd[1])) ||
        ((sub == "solve-drift-stop" || sub == "exchange") && cmd.size() == 1) ||
        (sub == "error-budget" && (cmd.size() == 1 || (cmd.size() == 3 && cmd[1] == "--plan" &&
                                                        (cmd[2] == "drift-stop" || parse_objective(cmd[2])))));
    if (!ok_cmd)
        fail(source, "/command",
             "one of [\"optimize\", \"closest|min-dv|min-time\"], [\"solve-drift-stop\"], "
             "[\"exchange\"], [\"error-budget\"], [\"error-budget\", \"--plan\", PLAN]");
    if (g.contains("axes")) {
        if (!g["axes"].is_array()) fail(source, "/axes", "must be an array");
        for (std::size_t k = 0; k < g["axes"].size(); ++k)
            out.axes.push_back(parse_axis(g["axes"][k], source, "/axes/" + std::to_string(k)));
        double n = 1;
        for (const auto& a : out.axes) n *= static_cast<double>(a.values.size());
        if (n > static_cast<double>(max_points))
            fail(source, "/axes", num(n) + " points is more than " + num(max_points));
    }
    if (g.contains("format")) {
        const json& f = g["format"];
        if (!f.is_string() || (f != "jsonl" && f != "csv")) fail(source, "/format", "\"jsonl\" or \"csv\"");
        out.csv = f == "csv";
    }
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

/// Result columns of each command, in order.
std::vector<std::string> result_keys(const SweepGrid& g) {
    const std::string& sub = g.command[0];
    if (sub == "optimize") return {"t_e", "t_m", "flight_time", "dv_norm", "value", "active_bounds"};
    if (sub == "solve-drift-stop") return {"t_e", "t_m", "flight_time", "dv_norm", "relative_A", "relative_B"};
    if (sub == "exchange") return {"dv_norm", "relative_C1", "relative_A", "relative_B", "drift_per_rev"};
    return {"t_e", "t_m", "timing_max_error_linear", "velocity_worst_direction_bound",
            "offcenter_max_drift_per_rev", "capture_probability"};
}

/// Runs the command on one scenario: (status, reason, results).
void compute(const SweepGrid& g, const Scenario& sc, json& row) {
    const std::string& sub = g.command[0];
    json r = json::object();
    std::vector<Warning> warnings = sc.warnings;
    auto warn = [&](const ExchangeResult& e) {
        for (Warning& w : cw_validity(sc.problem, e, sc.orbit_radius)) warnings.push_back(std::move(w));
    };
    auto no_solution = [&](const std::string& why) {
        row["status"] = "no_solution";
        row["reason"] = why;
    };
    if (sub == "optimize") {
        const OptimizeResult o = optimize(sc.problem, *parse_objective(g.command[1]), scenario_window(sc));
        if (o.status != OptimizeStatus::ok) return no_solution(o.reason);
        const Optimum& b = o.optima[0];
        warn(b.exchange);
        r = {{"t_e", b.exchange.t_e}, {"t_m", b.exchange.t_m}, {"flight_time", b.exchange.t_m - b.exchange.t_e},
             {"dv_norm", b.exchange.thrown.dv.norm()}, {"value", b.value}, {"active_bounds", b.active_bounds}};
    } else if (sub == "solve-drift-stop") {
        const double t_e = sc.throw_spec.t_e.value_or(sc.problem.epoch);
        // the first root, in the scenario's window and under its speed limit, as the CLI has it
        const DriftStopResult d =
            solve_drift_stop(sc.problem, t_e, drift_stop_request(sc, 1, std::nullopt).options);
        if (d.status != DriftStopStatus::ok) return no_solution(d.reason);
        const ExchangeResult& e = d.solutions[0];
        warn(e);
        const Shape s = shape(e.relative);
        r = {{"t_e", e.t_e}, {"t_m", e.t_m}, {"flight_time", e.t_m - e.t_e}, {"dv_norm", e.thrown.dv.norm()},
             {"relative_A", s.A}, {"relative_B", s.B}};
    } else if (sub == "exchange") {
        const ThrowTimes t = resolve_throw_times(sc, std::nullopt, std::nullopt);
        const ExchangeResult e = exchange(sc.problem, t.t_e, t.t_m);
        if (!e.ok()) return no_solution(std::string(explain(e.thrown.status)));
        warn(e);
        const Shape s = shape(e.relative);
        r = {{"dv_norm", e.thrown.dv.norm()}, {"relative_C1", e.relative[0]}, {"relative_A", s.A},
             {"relative_B", s.B}, {"drift_per_rev", s.drift_per_rev}};
    } else {
        ThrowTimes t{};
        if (g.command.size() == 3) {
            const PlannedThrow pt = plan_throw(sc.problem, g.command[2], sc.throw_spec.t_e.value_or(sc.problem.epoch),
                                               drift_stop_request(sc, 1, std::nullopt).options,
                                               scenario_window(sc));
            if (!pt.ok) return no_solution(pt.reason);
            t = {pt.t_e, pt.t_m};
        } else {
            t = resolve_throw_times(sc, std::nullopt, std::nullopt);
        }
        const ExchangeResult e = exchange(sc.problem, t.t_e, t.t_m);
        if (!e.ok()) return no_solution("the planned throw is singular");
        warn(e);
        const ErrorBudget b = error_budget(sc.problem, t.t_e, t.t_m, sc.errors.capture_radius);
        r = {{"t_e", t.t_e}, {"t_m", t.t_m}, {"timing_max_error_linear", b.timing.max_error_linear},
             {"velocity_worst_direction_bound", b.velocity.worst_direction_bound},
             {"offcenter_max_drift_per_rev", b.offcenter.max_drift_per_rev}};
        if (sc.has_errors) {
            r["capture_probability"] = monte_carlo(sc.problem, t.t_e, t.t_m, sc.errors, 1).capture_probability;
            if (!has_error_source(sc.errors)) warnings.push_back(no_error_source_warning(sc.errors.samples));
        }
    }
    row["status"] = "ok";
    row["results"] = std::move(r);
    // as in the CLI's JSON, without the message (JSONL only; the CSV keeps its columns)
    if (!warnings.empty()) {
        json ws = json::array();
        for (const Warning& w : warnings)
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

std::string run_point(const SweepGrid& g, std::size_t i) {
    json row;
    row["index"] = i;
    json values = json::object();
    const auto pv = point_values(g, i);
    for (const auto& [p, v] : pv) values[p] = v;
    row["values"] = values;
    try {
        json doc = json::parse(g.base_text);
        for (const auto& [p, v] : pv) {
            const json::json_pointer ptr(p);
            if (doc.contains(ptr) && !doc.at(ptr).is_number())
                throw InputError("axis " + p + ": the base scenario has a " +
                                 std::string(doc.at(ptr).type_name()) + " there, not a number");
            if (!doc.contains(ptr) && !doc.contains(ptr.parent_pointer()))
                throw InputError("axis " + p + ": no such field in the base scenario");
            doc[ptr] = v;
        }
        const Scenario sc = parse_scenario(doc.dump(), "point " + std::to_string(i));
        compute(g, sc, row);
    } catch (const std::exception& e) {
        row["status"] = "error";
        row["reason"] = e.what();
    }
    if (!g.csv) return row.dump() + "\n";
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
    return line;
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
            std::size_t pos = 0;
            while (pos < keep) {
                const auto nl = text.find('\n', pos);
                const std::string line = text.substr(pos, nl - pos);
                if (g.csv && pos == 0 && line.rfind("index,", 0) == 0) {
                    need_header = false;
                } else {
                    const long idx = row_index(line, g.csv);
                    if (idx < 0)
                        throw InputError(o.out_path + ": not a massx sweep output (line \"" +
                                         line.substr(0, 60) + "\")");
                    done.insert(static_cast<std::size_t>(idx));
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
    std::vector<std::string> rows(todo.size());
    std::vector<char> ready(todo.size(), 0);
    std::mutex m;
    std::condition_variable cv;
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (;;) {
            const std::size_t k = next.fetch_add(1);
            if (k >= todo.size()) return;
            std::string r = run_point(g, todo[k]);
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
        std::string r;
        {
            std::unique_lock<std::mutex> lock(m);
            cv.wait(lock, [&] { return ready[k] != 0; });
            r = std::move(rows[k]);
            rows[k].clear();
            rows[k].shrink_to_fit();
        }
        if (!write_failed && (std::fwrite(r.data(), 1, r.size(), out) != r.size() || std::fflush(out) != 0))
            write_failed = true;
        if (r.find("\"status\":\"ok\"") != std::string::npos || r.find(",ok,") != std::string::npos) ++sum.ok;
        else if (r.find("no_solution") != std::string::npos) ++sum.no_solution;
        else ++sum.error;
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
