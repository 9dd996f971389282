// massx for Python (pybind11): the subcommands, and vectorised CW building blocks for studies.
//
// A subcommand function fills its subcommand's typed options (commands.hpp) from its keyword
// arguments, checks them with the rules the command line declares (massx::check: the same
// defaults, the same values refused in the same words) and runs the command table's entry
// (massx::run_command), as `massx SUBCOMMAND SCENARIO --json` does; no command line is parsed.
// Its answer is the CLI's JSON report, as Python dicts and lists (propagate's states and
// --trajectory as NumPy arrays).
// Exceptions mirror the exit codes: massx.InputError (2), massx.NoAnswer (1), RuntimeError (3).
// The GIL is released while the library computes.

#include "massx/commands.hpp"
#include "massx/cw.hpp"
#include "massx/exchange.hpp"
#include "massx/oem.hpp"
#include "massx/frames.hpp"
#include "massx/scenario.hpp"
#include "massx/sweep.hpp"

#include <pybind11/numpy.h>
#include <pybind11/eval.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11_json/pybind11_json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

namespace py = pybind11;
using ojson = nlohmann::ordered_json;

namespace {

/// A validated scenario and the document it was read from (for to_dict).
struct PyScenario {
    massx::Scenario sc;
    nlohmann::json doc;
};

unsigned cores() { return std::max(1u, std::thread::hardware_concurrency()); }

/// An ordered JSON value as Python objects, in the report's key order.
py::object to_python(const ojson& j) {
    switch (j.type()) {
    case ojson::value_t::null: return py::none();
    case ojson::value_t::boolean: return py::bool_(j.get<bool>());
    case ojson::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case ojson::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case ojson::value_t::number_float: return py::float_(j.get<double>());
    case ojson::value_t::string: return py::str(j.get_ref<const std::string&>());
    case ojson::value_t::array: {
        py::list l;
        for (const auto& v : j) l.append(to_python(v));
        return l;
    }
    case ojson::value_t::object: {
        py::dict d;
        for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
        return d;
    }
    default: throw std::logic_error("massx: a JSON value of no known type");
    }
}

/// Rows of (t, position, velocity) as {"t": (N,), "position": (N, 3), "velocity": (N, 3)}.
struct Track {
    std::vector<double> t, rv; // rv: 6 per row
    [[nodiscard]] py::dict arrays() const {
        const auto n = static_cast<py::ssize_t>(t.size());
        py::array_t<double> tt(n), pos({n, py::ssize_t{3}}), vel({n, py::ssize_t{3}});
        auto T = tt.mutable_unchecked<1>();
        auto P = pos.mutable_unchecked<2>();
        auto V = vel.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < n; ++i) {
            T(i) = t[static_cast<std::size_t>(i)];
            for (py::ssize_t k = 0; k < 3; ++k) {
                P(i, k) = rv[static_cast<std::size_t>(6 * i + k)];
                V(i, k) = rv[static_cast<std::size_t>(6 * i + 3 + k)];
            }
        }
        py::dict d;
        d["t"] = tt;
        d["position"] = pos;
        d["velocity"] = vel;
        return d;
    }
};

/// propagate's "states" list of {"t", "position", "velocity"} as one Track.
py::dict states_arrays(const ojson& states) {
    Track tr;
    for (const auto& s : states) {
        tr.t.push_back(s["t"].get<double>());
        for (const char* k : {"position", "velocity"})
            for (const auto& x : s[k]) tr.rv.push_back(x.get<double>());
    }
    return tr.arrays();
}

/// A trajectory table (reports.hpp) as one Track per body, in the order the bodies first
/// appear; a keep's rows (no body) as "relative", its position the along-track, cross-track
/// and radial offsets (velocity zero).
py::dict trajectory_arrays(const massx::TrajectoryTable& table) {
    std::vector<std::string> order;
    std::map<std::string, Track> bodies;
    for (const auto& r : table.rows) {
        const std::string body = r.body != nullptr ? r.body : "relative";
        auto [it, fresh] = bodies.try_emplace(body);
        if (fresh) order.push_back(body);
        it->second.t.push_back(r.t);
        for (int k = 0; k < 6; ++k) it->second.rv.push_back(k < table.width ? r.values[k] : 0.0);
    }
    py::dict d;
    for (const auto& b : order) d[py::str(b)] = bodies.at(b).arrays();
    return d;
}

/// A temporary file name, removed when this goes out of scope.
struct TempFile {
    std::string path;
    explicit TempFile(const char* suffix) {
        std::string tmpl = (std::filesystem::temp_directory_path() / "massx-py-XXXXXX").string() + suffix;
        const int fd = ::mkstemps(tmpl.data(), static_cast<int>(std::char_traits<char>::length(suffix)));
        if (fd < 0) throw std::runtime_error("massx: cannot create a temporary file in " + tmpl);
        ::close(fd);
        path = tmpl;
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    ~TempFile() { std::remove(path.c_str()); }
};

// ---------------------------------------------------------------------------------------------
// Keyword arguments into the subcommands' typed options (commands.hpp), checked with the rules
// the command line declares (massx::check): the same defaults, the same values refused in the
// same words. A value of the wrong type is refused naming the option as the command line does.

[[noreturn]] void wrong_type(const char* option, const char* what, const py::handle& v) {
    throw massx::InputError(std::string(option) + ": must be " + what + ", got " +
                            py::repr(v).cast<std::string>());
}

/// A number (int or float, not bool or str).
double number(const char* option, const py::handle& v) {
    if (PyBool_Check(v.ptr()) || py::isinstance<py::str>(v) || !PyNumber_Check(v.ptr()))
        throw massx::InputError(std::string(option) + ": not a number: " + py::str(v).cast<std::string>());
    return py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
}

std::optional<double> opt_number(const char* option, const py::object& v) {
    if (v.is_none()) return std::nullopt;
    return number(option, v);
}

/// An integer of type T (None: nullopt); `ranged`: refused, as the command line refuses it,
/// outside the option's range (integer_option_message) before it is narrowed to T.
template <class T> std::optional<T> opt_count(const char* option, const py::object& v, bool ranged = true) {
    if (v.is_none()) return std::nullopt;
    if (py::isinstance<py::float_>(v)) { // 1e5, as the command line takes it: integral floats
        const double x = v.cast<double>();
        if (!(std::isfinite(x) && x == std::floor(x) && std::abs(x) <= 9007199254740992.0))
            throw massx::InputError(std::string(option) + ": must be an integer, got " + py::repr(v).cast<std::string>());
        return opt_count<T>(option, py::int_(static_cast<long long>(x)), ranged);
    }
    if (PyBool_Check(v.ptr()) || !py::isinstance<py::int_>(v)) wrong_type(option, "an integer", v);
    if (ranged) {
        const auto x = static_cast<long double>(py::float_(v).cast<double>());
        const std::string m = massx::integer_option_message(option, x, py::str(v).cast<std::string>());
        if (!m.empty()) throw massx::InputError(std::string(option) + ": " + m);
    }
    try {
        return v.cast<T>();
    } catch (const py::cast_error&) {
        wrong_type(option, std::is_signed_v<T> ? "an integer in range" : "a non-negative integer", v);
    }
}

std::string text(const char* option, const py::object& v) {
    if (!py::isinstance<py::str>(v)) wrong_type(option, "a string", v);
    return v.cast<std::string>();
}

std::string opt_text(const char* option, const py::object& v) { return v.is_none() ? "" : text(option, v); }

/// A sequence of three numbers (None: empty).
std::vector<double> vector3(const char* option, const py::object& v) {
    if (v.is_none()) return {};
    if (!py::isinstance<py::sequence>(v) || py::isinstance<py::str>(v) || py::len(v) != 3)
        throw massx::InputError(std::string(option) + ": needs three components [vx, vy, vz] (m/s)");
    std::vector<double> out;
    for (const py::handle x : v) out.push_back(number(option, x));
    return out;
}

void safety_revs(massx::CommonOptions& c, const py::object& v) {
    if (!v.is_none()) c.safety_revs = number("--safety-revs", v);
}

[[noreturn]] void raise_no_answer(const std::string& reason, const py::object& report) {
    const py::object cls = py::module_::import("massx").attr("NoAnswer");
    const py::object e = cls(reason, report);
    PyErr_SetObject(cls.ptr(), e.ptr());
    throw py::error_already_set();
}

/// Runs the command on checked options and a scenario, as `massx SUBCOMMAND SCENARIO --json`.
/// `trajectory`: None, a file name (written as --trajectory writes it) or True (read back into
/// the report's "trajectory" key as NumPy arrays).
py::object run(const PyScenario& s, const massx::Command& c, massx::CommandArgs& o,
               const py::object& trajectory = py::none()) {
    massx::CommonOptions& common = o.common;
    common.json = true;
    if (py::isinstance<py::bool_>(trajectory)) common.trajectory_arrays = trajectory.cast<bool>();
    else if (!trajectory.is_none()) common.trajectory = py::str(trajectory);
    massx::Outcome out;
    {
        const py::gil_scoped_release free;
        out = massx::run_command(c, o, &s.sc);
    }
    py::object report = out.json.is_null() ? py::object(py::none()) : to_python(out.json);
    if (&c == &massx::propagate_command && out.json.contains("states"))
        report["states"] = states_arrays(out.json["states"]);
    if (!out.answered) raise_no_answer(out.reason, report);
    if (out.trajectory) report["trajectory"] = trajectory_arrays(*out.trajectory);
    return report;
}

// ---------------------------------------------------------------------------------------------
// Scenarios

/// Finite numbers only: JSON text cannot carry NaN or infinity, a dict can.
void check_finite(const nlohmann::json& j, const std::string& at, const std::string& source) {
    if (j.is_number_float() && !std::isfinite(j.get<double>()))
        throw massx::InputError(source + ": " + (at.empty() ? "/" : at) +
                                ": must be a finite number, got " + py::repr(py::float_(j.get<double>())).cast<std::string>());
    auto child = [&](const std::string& key) {
        std::string p = at;
        p += '/';
        p += key;
        return p;
    };
    if (j.is_object())
        for (const auto& [k, v] : j.items()) check_finite(v, child(k), source);
    if (j.is_array())
        for (std::size_t i = 0; i < j.size(); ++i) check_finite(j[i], child(std::to_string(i)), source);
}

PyScenario scenario_load(const py::object& path) {
    const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
    PyScenario s;
    s.sc = massx::load_scenario(p);
    std::ifstream in(p);
    s.doc = nlohmann::json::parse(in);
    return s;
}

PyScenario scenario_from_dict(const py::object& d, const std::string& source) {
    PyScenario s;
    try {
        s.doc = pyjson::to_json(d);
    } catch (const std::runtime_error& e) {
        throw massx::InputError(source + ": not JSON data: " + e.what());
    }
    check_finite(s.doc, "", source);
    s.sc = massx::parse_scenario(s.doc.dump(), source);
    return s;
}

const PyScenario& scenario_of(const py::object& o) {
    if (py::isinstance<PyScenario>(o)) return o.cast<const PyScenario&>();
    throw py::type_error("massx: expected a massx.Scenario (Scenario.load(path) or Scenario.from_dict(d)), got " +
                         py::repr(py::type::of(o)).cast<std::string>());
}

// ---------------------------------------------------------------------------------------------
// Vectorised building blocks

using darray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<py::ssize_t> shape_of(const py::array& a) { return {a.shape(), a.shape() + a.ndim()}; }

template <class... Tail> std::vector<py::ssize_t> with(std::vector<py::ssize_t> s, Tail... tail) {
    (s.push_back(tail), ...);
    return s;
}

darray cw_stm(const darray& tau, double omega) {
    massx::check_mean_motion(omega, "massx.cw_stm");
    darray out(with(shape_of(tau), 6, 6));
    const double* t = tau.data();
    double* o = out.mutable_data();
    const py::gil_scoped_release free;
    for (py::ssize_t i = 0; i < tau.size(); ++i) {
        const massx::Mat6 p = massx::stm(t[i], omega);
        Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(o + 36 * i) = p;
    }
    return out;
}

massx::State state_of(const darray& a, const char* what) {
    if (a.size() != 6) throw massx::InputError(std::string(what) + ": a state of 6 numbers (x, y, z, vx, vy, vz)");
    return Eigen::Map<const massx::State>(a.data());
}

darray cw_propagate(const darray& state, const darray& tau, double omega) {
    massx::check_mean_motion(omega, "massx.cw_propagate");
    const massx::State x0 = state_of(state, "massx.cw_propagate: state");
    darray out(with(shape_of(tau), 6));
    const double* t = tau.data();
    double* o = out.mutable_data();
    const py::gil_scoped_release free;
    for (py::ssize_t i = 0; i < tau.size(); ++i)
        Eigen::Map<massx::State>(o + 6 * i) = massx::propagate(x0, t[i], omega);
    return out;
}

void check_times(const darray& t, const char* what) {
    const double* p = t.data();
    for (py::ssize_t i = 0; i < t.size(); ++i)
        if (!std::isfinite(p[i]) || std::abs(p[i]) > massx::max_time)
            throw massx::InputError(std::string(what) + ": must be finite times within 1e12 s, got " +
                                    py::repr(py::float_(p[i])).cast<std::string>() + " at index " +
                                    std::to_string(i));
}

darray body_states(const py::object& scenario, const darray& t, const std::string& body) {
    const massx::Scenario& sc = scenario_of(scenario).sc;
    if (body != "thrower" && body != "catcher")
        throw massx::InputError("massx.states: body: thrower or catcher, got \"" + body + "\"");
    check_times(t, "massx.states: t");
    const massx::Body& b = body == "catcher" ? sc.problem.catcher : sc.problem.thrower;
    darray out(with(shape_of(t), 6));
    const double* tt = t.data();
    double* o = out.mutable_data();
    const py::gil_scoped_release free;
    for (py::ssize_t i = 0; i < t.size(); ++i) // as propagate samples them (cw.cpp)
        Eigen::Map<massx::State>(o + 6 * i) =
            massx::from_paper(massx::propagate(b.state, tt[i] - sc.problem.epoch, sc.problem.omega), sc.frame);
    return out;
}

py::object drift_stop_dvx(const py::object& scenario, const py::object& payload_mass) {
    massx::ExchangeProblem p = scenario_of(scenario).sc.problem;
    if (payload_mass.is_none()) return py::float_(massx::drift_stop_dvx(p));
    const darray m = payload_mass.cast<darray>();
    darray out(shape_of(m));
    const double* mm = m.data();
    double* o = out.mutable_data();
    for (py::ssize_t i = 0; i < m.size(); ++i) {
        p.payload_mass = mm[i];
        massx::validate_fields(p); // the masses' limits, naming payload.mass
        o[i] = massx::drift_stop_dvx(p);
    }
    return out;
}

py::object throw_dv(const py::object& scenario, const py::object& t_e, const py::object& t_m,
                    bool with_status) {
    const massx::Scenario& sc = scenario_of(scenario).sc;
    const py::object b = py::module_::import("numpy").attr("broadcast_arrays")(t_e.cast<darray>(), t_m.cast<darray>());
    const darray te = b.attr("__getitem__")(0).cast<darray>(), tm = b.attr("__getitem__")(1).cast<darray>();
    check_times(te, "massx.throw_dv: t_e");
    check_times(tm, "massx.throw_dv: t_m");
    darray dv(with(shape_of(te), 3));
    py::array_t<std::int8_t> status(shape_of(te));
    const double *e = te.data(), *m = tm.data();
    double* o = dv.mutable_data();
    std::int8_t* st = status.mutable_data();
    {
        const py::gil_scoped_release free;
        const massx::ExchangeProblem& p = sc.problem;
        for (py::ssize_t i = 0; i < te.size(); ++i) {
            // the library's own throw, in the scenario's frame (report.cpp)
            const massx::ThrowSolution s = massx::aimed_throw(p, e[i], m[i]);
            st[i] = static_cast<std::int8_t>(s.status);
            Eigen::Map<massx::Vec3>(o + 3 * i) =
                s.status == massx::ThrowStatus::ok ? massx::from_paper(s.dv, sc.frame)
                                                   : massx::Vec3::Constant(std::nan(""));
        }
    }
    if (with_status) return py::make_tuple(dv, status);
    return dv;
}

// ---------------------------------------------------------------------------------------------
// Sweeps

py::object sweep(const py::object& grid, const py::object& jobs, const py::object& shard,
                 bool resume, const py::object& out) {
    massx::SweepGrid g;
    if (py::isinstance<py::dict>(grid)) {
        check_finite(pyjson::to_json(grid), "", "grid");
        // Python's json keeps the dict's order: the grid's identity is that of the same file
        const std::string text = py::str(py::module_::import("json").attr("dumps")(grid));
        g = massx::parse_grid(text, "grid", std::filesystem::current_path().string());
    } else {
        g = massx::load_grid(py::str(py::module_::import("os").attr("fspath")(grid)));
    }
    massx::SweepOptions so;
    so.jobs = jobs.is_none() ? cores() : jobs.cast<unsigned>();
    if (so.jobs < 1 || so.jobs > 256) throw massx::InputError("--jobs: must be in [1, 256]");
    if (!shard.is_none()) {
        const auto t = shard.cast<std::pair<std::size_t, std::size_t>>();
        so.shard = t.first;
        so.shards = t.second;
    }
    so.resume = resume;
    std::optional<TempFile> tmp;
    if (out.is_none()) {
        tmp.emplace(g.csv ? ".csv" : ".jsonl");
        std::remove(tmp->path.c_str()); // run_sweep refuses an existing file without resume
        so.out_path = tmp->path;
    } else {
        so.out_path = py::str(py::module_::import("os").attr("fspath")(out));
    }
    {
        const py::gil_scoped_release free;
        (void)massx::run_sweep(g, so);
    }
    std::ifstream in(so.out_path);
    py::list rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        if (g.csv) rows.append(py::str(line));
        else rows.append(to_python(ojson::parse(line)));
    }
    return rows;
}

/// For bench/python_bench.py: the seconds of each of `repeats` library calls run_command(o, sc),
/// the words parsed once beforehand (or, with parse, at every call as a Python call parses
/// them): what a Python call costs without the binding.
std::vector<double> library_seconds(const py::object& scenario, const std::vector<std::string>& words,
                                    int repeats, bool parse) {
    const massx::Scenario& sc = scenario_of(scenario).sc;
    massx::Invocation o = massx::parse_command_words(words, cores());
    std::vector<double> out;
    const py::gil_scoped_release free;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        if (parse) o = massx::parse_command_words(words, cores());
        o.args->common.json = true;
        const massx::Outcome r = massx::run_command(o, sc);
        out.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (r.json.is_null()) throw std::logic_error("massx._library_seconds: no report");
    }
    return out;
}

} // namespace

PYBIND11_MODULE(massx, m) {
    m.doc() = R"(massx: satellite formation flying controlled by mass exchange, from Python.

One satellite throws a payload that another catches (Clohessy-Wiltshire relative motion;
Shestakov & Ivanov, KIAM preprint 69, 2014). Units are SI (m, m/s, s, kg, rad); times are
absolute (s, the scenario's epoch included); vectors are in the scenario's frame ("paper",
"rsw" or "lvlh", docs/cli.md "Frames") unless a function says otherwise; the constants C1..C6 are
always those of eq. (4) in the paper's frame.

Each subcommand function returns what `massx SUBCOMMAND SCENARIO --json` prints, parsed
(dicts and lists; propagate's states and trajectories as NumPy arrays). Bad input raises
massx.InputError with the CLI's message (the JSON path or option and the value); a valid
question without an answer raises massx.NoAnswer (the CLI's exit code 1) with the reason and
the report, when the CLI prints one. The GIL is released while the library computes.)";
    m.attr("__version__") = MASSX_VERSION;

    py::register_exception<massx::InputError>(m, "InputError", PyExc_ValueError);
    m.attr("InputError").attr("__doc__") =
        "Bad input: a scenario field (the message names its JSON path and value), a file, or an "
        "option (named as on the command line, e.g. --te). The CLI's exit code 2.";
    py::exec(R"(
class NoAnswer(Exception):
    """A valid question without an answer (the CLI's exit code 1): no root in the window, a
    singular transfer, no feasible throw, no minimum. `reason` is the CLI's one line;
    `report` the JSON report the CLI prints with it (a dict), or None when it prints none."""

    def __init__(self, reason, report=None):
        super().__init__(reason)
        self.reason = reason
        self.report = report
)",
             m.attr("__dict__"));

    py::class_<PyScenario>(m, "Scenario", R"(A validated scenario (docs/cli.md "Scenario files").

Immutable: change its dict and read it again, Scenario.from_dict(d).)")
        .def_static("load", &scenario_load, py::arg("path"),
                    "Reads and validates a scenario file (JSON, SI units, vectors in its frame). "
                    "Raises InputError with the CLI's message: the JSON path and the value.")
        .def_static("from_dict", &scenario_from_dict, py::arg("d"), py::arg("source") = "scenario",
                    "Validates a scenario given as a dict, as Scenario.load validates a file; "
                    "`source` names it in messages where the CLI names the file. NaN and "
                    "infinity are refused with their JSON path.")
        .def("to_dict", [](const PyScenario& s) { return pyjson::from_json(s.doc); },
             "The scenario as a dict, as it was given (from_dict(to_dict()) is the same scenario).")
        .def_property_readonly("name", [](const PyScenario& s) { return s.sc.name; })
        .def_property_readonly("source", [](const PyScenario& s) { return s.sc.source; },
                               "The file name, or from_dict's source: how messages name it.")
        .def_property_readonly("frame", [](const PyScenario& s) { return std::string(massx::frame_name(s.sc.frame)); },
                               "The frame of the scenario's vectors: paper, rsw or lvlh.")
        .def_property_readonly("mean_motion", [](const PyScenario& s) { return s.sc.problem.omega; },
                               "Mean motion of the reference orbit, 1/s.")
        .def_property_readonly("epoch", [](const PyScenario& s) { return s.sc.problem.epoch; },
                               "Absolute time at which the states hold, s.")
        .def("__repr__", [](const PyScenario& s) {
            return "massx.Scenario(" + py::repr(py::str(s.sc.name)).cast<std::string>() + ", source=" +
                   py::repr(py::str(s.sc.source)).cast<std::string>() + ")";
        });

    const auto none = py::none();
    m.def(
        "propagate",
        [](const py::object& sc, const py::object& body, const py::object& to, const py::object& step) {
            massx::PropagateOptions o;
            if (!body.is_none()) o.body = text("--body", body);
            o.to = opt_number("--to", to);
            o.step = opt_number("--step", step);
            massx::check(o);
            return run(scenario_of(sc), massx::propagate_command, o);
        },
        py::arg("scenario"), py::kw_only(), py::arg("body") = none, py::arg("to") = none, py::arg("step") = none,
        R"(massx propagate: one satellite's CW orbit, sampled (paper 1.1).

body: "thrower" (default) or "catcher"; to: end time, absolute s (default epoch + 1 period);
step: s (default 1/24 period). Returns the CLI's JSON report: the constants C (eq. 4, paper
frame, m), A, B (m), phi, psi (rad), drift_per_rev (m), and "states" as NumPy arrays
{"t": (N,) s, "position": (N, 3) m, "velocity": (N, 3) m/s} in the scenario's frame.)");
    m.def(
        "exchange",
        [](const py::object& sc, const py::object& te, const py::object& tm, const py::object& trajectory,
           const py::object& sr, const py::object& dv) {
            massx::ExchangeOptions o;
            o.te = opt_number("--te", te);
            o.tm = opt_number("--tm", tm);
            safety_revs(o.common, sr);
            o.dv = vector3("--dv", dv);
            massx::check(o);
            return run(scenario_of(sc), massx::exchange_command, o, trajectory);
        },
        py::arg("scenario"), py::kw_only(), py::arg("te") = none, py::arg("tm") = none,
        py::arg("trajectory") = none, py::arg("safety_revs") = none, py::arg("dv") = none,
        R"(massx exchange: one throw at t_e caught at t_m (paper 1.2-1.3).

te, tm: absolute s (default: the scenario's throw block). dv: [vx, vy, vz] m/s, scenario frame:
the throw as given, not aimed (the report's throw gains miss, captured). Returns the CLI's JSON report: the
throw (dv in m/s, scenario frame), the states at each event, the orbits after. trajectory:
a file name (written as --trajectory writes it) or True: the report gains "trajectory",
{body: {"t", "position", "velocity"}} NumPy arrays for thrower, payload, catcher and relative
(thrower - catcher after the exchange), scenario frame, from the epoch to one period after
the catch. safety_revs: the horizon of the "safety" block (closest approaches, m and s), in
revolutions after the catch (default 10). Raises NoAnswer when no throw reaches the catcher.)");
    m.def(
        "solve_drift_stop",
        [](const py::object& sc, const py::object& roots, const py::object& window, const py::object& te,
           bool both_closed, const py::object& trajectory, const py::object& sr) {
            massx::DriftStopCommandOptions o;
            o.roots = opt_count<std::size_t>("--roots", roots).value_or(o.roots);
            o.window = opt_number("--window", window);
            o.te = opt_number("--te", te);
            o.both_closed = both_closed;
            safety_revs(o.common, sr);
            massx::check(o);
            return run(scenario_of(sc), massx::drift_stop_command, o, trajectory);
        },
        py::arg("scenario"), py::kw_only(), py::arg("roots") = none, py::arg("window") = none,
        py::arg("te") = none, py::arg("both_closed") = false, py::arg("trajectory") = none,
        py::arg("safety_revs") = none,
        R"(massx solve-drift-stop: catch times that stop the relative drift, C1bar = 0 (paper 2.1).

roots: how many (default 3); window: the longest flight t_m - t_e, s; te: throw time,
absolute s; both_closed: close both orbits (2.2). Returns the CLI's JSON report (solutions in
increasing t_m, dv in m/s in the scenario's frame, each with its "safety"). trajectory and
safety_revs as for exchange (trajectory: the first root).)");
    m.def(
        "optimize",
        [](const py::object& sc, const std::string& objective, const py::object& trajectory,
           const py::object& sr) {
            massx::OptimizeOptions o;
            o.objective = objective;
            safety_revs(o.common, sr);
            massx::check(o);
            return run(scenario_of(sc), massx::optimize_command, o, trajectory);
        },
        py::arg("scenario"), py::arg("objective"), py::kw_only(), py::arg("trajectory") = none,
        py::arg("safety_revs") = none,
        R"(massx optimize: the best drift-stopping throw in the scenario's search window (paper 3).

objective: "closest", "min-dv" or "min-time". Returns the CLI's JSON report: "best" (t_e,
t_m in absolute s, dv in m/s in the scenario's frame), the local optima, the window.
trajectory and safety_revs as for exchange. Releases the GIL.)");
    m.def(
        "error_budget",
        [](const py::object& sc, const py::object& te, const py::object& tm, const py::object& plan,
           const py::object& samples, const py::object& seed, const py::object& threads) {
            massx::ErrorBudgetOptions o;
            o.te = opt_number("--te", te);
            o.tm = opt_number("--tm", tm);
            o.plan = opt_text("--plan", plan);
            o.samples = opt_count<std::uint64_t>("--samples", samples);
            o.seed = opt_count<std::uint64_t>("--seed", seed, false);
            o.threads = opt_count<unsigned>("--threads", threads).value_or(cores());
            massx::check(o);
            return run(scenario_of(sc), massx::error_budget_command, o);
        },
        py::arg("scenario"), py::kw_only(), py::arg("te") = none, py::arg("tm") = none, py::arg("plan") = none,
        py::arg("samples") = none, py::arg("seed") = none, py::arg("threads") = none,
        R"(massx error-budget: how precise the throw must be (paper 4).

te, tm: absolute s, or plan: "drift-stop", "closest", "min-dv" or "min-time"; samples, seed:
the Monte Carlo (default: the scenario's errors block); threads: Monte Carlo threads (default
all cores; the numbers do not depend on it). Returns the CLI's JSON report (miss in m, bounds
in m/s and s, capture probability). Releases the GIL.)");
    m.def(
        "truth",
        [](const py::object& sc, const py::object& te, const py::object& tm, const py::object& plan,
           const py::object& gravity, bool retarget, const py::object& revs, const py::object& trajectory,
           const py::object& oem, const py::object& sr, const py::object& dv, const py::object& oem_version) {
            massx::TruthOptions o;
            o.te = opt_number("--te", te);
            o.tm = opt_number("--tm", tm);
            o.dv = vector3("--dv", dv);
            o.plan = opt_text("--plan", plan);
            o.gravity = opt_text("--gravity", gravity);
            o.retarget = retarget;
            o.revs = opt_count<int>("--revs", revs);
            if (!oem.is_none()) o.common.oem = py::str(oem);
            if (!oem_version.is_none()) {
                o.common.oem_version = opt_text("--oem-version", oem_version);
                massx::check_oem_version(o.common.oem_version);
            }
            safety_revs(o.common, sr);
            massx::check(o);
            return run(scenario_of(sc), massx::truth_command, o, trajectory);
        },
        py::arg("scenario"), py::kw_only(), py::arg("te") = none, py::arg("tm") = none, py::arg("plan") = none,
        py::arg("gravity") = none, py::arg("retarget") = false, py::arg("revs") = none,
        py::arg("trajectory") = none, py::arg("oem") = none, py::arg("safety_revs") = none, py::arg("dv") = none,
        py::arg("oem_version") = none,
        R"(massx truth: the plan flown in two-body (+ J2) gravity (docs/truth.md).

te, tm: absolute s, or plan as for error_budget; dv: [vx, vy, vz] m/s, scenario frame: fly
that throw as given, not aimed (with te, tm; not with plan); gravity: "two-body" or "j2";
retarget: correct the plan; revs: revolutions of the drift fit (default 10); oem: a CCSDS OEM
file to write; oem_version: "2.0" (default, one file) or "1.0" (GMAT's, one file per body, oem with
-thrower, -catcher, -payload before its extension). Needs orbit.inclination_deg. Returns the CLI's JSON report: the miss at t_m (m,
the scenario's frame), whether it is captured (else the payload is lost), the drift per
revolution (m/rev), and "flight": every body's state before and after the throw and the catch
of the flight the files show (the retarget's with retarget=True). trajectory as for exchange.)");
    m.def(
        "campaign",
        [](const py::object& sc, const py::object& trajectory) {
            massx::CampaignOptions o;
            return run(scenario_of(sc), massx::campaign_command, o, trajectory);
        },
        py::arg("scenario"), py::kw_only(), py::arg("trajectory") = none,
        R"(massx campaign: a sequence of exchanges, the scenario's campaign block (docs/campaign.md).

Goal "reshape": the cheapest sequence (sum of |dv|, m/s) reaching the target A, B (m) with no
drift. Returns the CLI's JSON report: the sequence (who throws, t_e, t_m in s, dv in m/s, the
orbit after), total_dv, final, violations, propellant_equivalent (kg), runner_ups.
trajectory as for exchange (thrower, catcher, payload, relative).)");
    m.def("sweep", &sweep, py::arg("grid"), py::kw_only(), py::arg("jobs") = none, py::arg("shard") = none,
          py::arg("resume") = false, py::arg("out") = none,
          R"(massx sweep: a grid of scenarios through one subcommand, one row per point.

grid: a grid file name or a dict (docs/cli.md "sweep"; a relative "base" is then relative to the
current directory). jobs: threads (default all cores; the rows do not depend on it); shard:
(I, N), the I-th of N contiguous blocks; resume and out as --resume and --out. Returns the
rows in index order: dicts (JSONL grids) or the CSV lines (str). Releases the GIL.)");

    m.def("cw_stm", &cw_stm, py::arg("tau"), py::arg("omega"),
          R"(CW state transition matrix Phi(tau), eq. (1), paper frame.

tau: elapsed time(s), s (any shape, any sign); omega: mean motion, 1/s. Returns an array of
shape tau.shape + (6, 6): state(t0 + tau) = Phi(tau) @ state(t0), states (x, y, z, vx, vy, vz)
in m and m/s.)");
    m.def("cw_propagate", &cw_propagate, py::arg("state"), py::arg("tau"), py::arg("omega"),
          R"(A CW state (6 numbers, m and m/s, paper frame) propagated by each tau (s, any shape):
an array of shape tau.shape + (6,), Phi(tau) @ state.)");
    m.def("states", &body_states, py::arg("scenario"), py::arg("t"), py::arg("body") = "thrower",
          R"(The states of a satellite before any exchange at absolute times t (s, any shape), as
propagate samples them: an array of shape t.shape + (6,) (m, m/s) in the scenario's frame.)");
    m.def("drift_stop_dvx", &drift_stop_dvx, py::arg("scenario"), py::arg("payload_mass") = none,
          R"(The closed-form along-track ejection velocity that stops the drift, m/s:
dvx* = omega M_t M_c (C1_t - C1_c) / (m (M_t + M_c + m)), whatever t_e and t_m (docs/cli.md
"Model"). With payload_mass (kg, any shape), one value per mass: an array of that shape.)");
    m.def("throw_dv", &throw_dv, py::arg("scenario"), py::arg("t_e"), py::arg("t_m"), py::kw_only(),
          py::arg("status") = false,
          R"(The throw's ejection velocity dv for throws at t_e caught at t_m (absolute s; arrays,
broadcast together), eq. (8): an array of shape broadcast(t_e, t_m).shape + (3,) in m/s in the
scenario's frame, element by element exchange()'s throw.dv; NaN where no throw reaches the
catcher. status=True also returns an int8 array: 0 ok, 1 nonpositive_flight_time,
2 in_plane_singular, 3 out_of_plane_singular (massx.THROW_STATUS names them).)");
    m.def(
        "_commands",
        [] {
            py::list l;
            for (const massx::Command* c : massx::command_table()) l.append(py::str(std::string(c->name)));
            return l;
        },
        "The command table's names, in order (for the tests: each has a function here).");
    m.def("_library_seconds", &library_seconds, py::arg("scenario"), py::arg("words"), py::arg("repeats"), py::arg("parse") = false,
          "For bench/python_bench.py: seconds of each library call run_command(words) in C++.");
    m.attr("THROW_STATUS") = py::make_tuple("ok", "nonpositive_flight_time", "in_plane_singular", "out_of_plane_singular");
}
