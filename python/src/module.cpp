// The `asperity` Python module: numpy arrays in and out over the C++ library. Keyword
// defaults are read from the library's options structs (one source of defaults); every
// computation releases the GIL; library errors become ValueError (bad mesh, options or file
// content) or OSError (files).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/codec/codec_target.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/io/colormap.h"
#include "asperity/io/image.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/compare.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/estimators.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/render/render.h"
#include "asperity/render/report.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/roughness_json.h"
#include "asperity/runs/batch.h"
#include "asperity/runs/roughness_maps.h"
#include "asperity/runs/run_record.h"
#include "asperity/tiles/tiles.h"

namespace py = pybind11;
using namespace asperity;

namespace {

// ------------------------------------------------------------------------ arguments

// Every argument is taken as a Python object and converted here, so that a wrong type or value
// gets a one-line TypeError or ValueError naming the argument. (pybind11's own mismatch error
// lists the repr of every argument, a list of a million vertices included, and reports a
// number that does not fit, such as 10**400, as RuntimeError.) The ranges are the library's:
// its validate() functions, which the CLI calls too, raise InvalidInput, a ValueError.

std::string type_name(const py::handle& h) {
  return py::str(py::type::handle_of(h).attr("__name__"));
}

// A real number: float, int, or anything with __float__ (numpy scalars of any width); not
// bool, str or None. An int too large for a double (10**400) is a ValueError.
double as_double(const py::handle& h, const std::string& name) {
  if (h.is_none() || PyBool_Check(h.ptr()) || py::isinstance<py::str>(h) ||
      py::isinstance<py::bytes>(h))
    throw py::type_error(name + " must be a number, got " + type_name(h));
  const double x = PyFloat_AsDouble(h.ptr());
  if (x == -1.0 && PyErr_Occurred()) {
    const bool overflow = PyErr_ExceptionMatches(PyExc_OverflowError);
    PyErr_Clear();
    if (overflow) throw py::value_error(name + " is too large to be a float");
    throw py::type_error(name + " must be a number, got " + type_name(h));
  }
  return x;
}

// A whole number: int or a numpy integer (anything with __index__), not bool; one outside the
// range of a C int is a ValueError (the library's checks then bound it further).
int as_int(const py::handle& h, const std::string& name) {
  if (PyBool_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw py::type_error(name + " must be an integer, got " + type_name(h));
  const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || v < INT_MIN || v > INT_MAX) {
    std::string text = py::str(index);
    if (text.size() > 24) text = text.substr(0, 20) + "...";
    throw py::value_error(name + " = " + text + " is out of range");
  }
  return static_cast<int>(v);
}

bool as_bool(const py::handle& h, const std::string& name) {
  const bool numpy_bool = py::hasattr(h, "dtype") && py::hasattr(h, "ndim") &&
                          py::cast<int>(h.attr("ndim")) == 0 &&
                          py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "b";
  if (!PyBool_Check(h.ptr()) && !numpy_bool)
    throw py::type_error(name + " must be True or False, got " + type_name(h));
  return PyObject_IsTrue(h.ptr()) == 1;
}

std::string as_str(const py::handle& h, const std::string& name) {
  if (!py::isinstance<py::str>(h))
    throw py::type_error(name + " must be a str, got " + type_name(h));
  return py::cast<std::string>(h);
}

// A file path: str or os.PathLike (pathlib.Path).
std::string as_path(const py::handle& h, const std::string& name) {
  if (py::isinstance<py::str>(h)) return py::cast<std::string>(h);
  if (py::hasattr(h, "__fspath__")) {
    const py::object p = h.attr("__fspath__")();
    if (py::isinstance<py::str>(p)) return py::cast<std::string>(p);
  }
  throw py::type_error(name + " must be a path (str or os.PathLike), got " + type_name(h));
}

// A list or tuple (not a str, which would iterate its characters), each element converted.
template <class T, class Convert>
std::vector<T> as_list(const py::handle& h, const std::string& name, Convert convert) {
  if (!py::isinstance<py::list>(h) && !py::isinstance<py::tuple>(h))
    throw py::type_error(name + " must be a list, got " + type_name(h));
  std::vector<T> out;
  size_t k = 0;
  for (const py::handle& e : h) out.push_back(convert(e, name + "[" + std::to_string(k++) + "]"));
  return out;
}

// --------------------------------------------------------------------------- arrays

// Any array-like (numpy array, nested lists) as a numpy array, or a short TypeError: the
// argument's type, never its repr.
py::array as_array(const py::handle& h, const std::string& name, const char* what) {
  if (py::isinstance<py::array>(h)) return py::reinterpret_borrow<py::array>(h);
  py::array a;
  try {
    a = py::module_::import("numpy").attr("asarray")(h);
  } catch (const py::error_already_set&) {
    throw py::type_error(name + " must be " + what + ", got a " + type_name(h) +
                         " that numpy cannot read as one (ragged or not numbers)");
  }
  return a;
}

std::string shape_of(const py::array& a) {
  std::string out = "(";
  for (ssize_t k = 0; k < a.ndim(); ++k)
    out += (k ? ", " : "") + std::to_string(a.shape(k)) + (a.ndim() == 1 ? "," : "");
  return out + ")";
}

// A (n, 3) array of real numbers as the library's positions (one copy: TriMesh owns its
// arrays). Integer arrays are converted; anything else is refused with the argument's name.
Positions to_positions(const py::handle& h, const char* name) {
  const py::array a = as_array(h, name, "an (n, 3) array of real numbers");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + " must have shape (n, 3), got " + shape_of(a));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + " must hold real numbers, got dtype " +
                          std::string(py::str(a.dtype())));
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  Positions V(d.shape(0), 3);
  if (d.size()) std::memcpy(V.data(), d.data(), sizeof(double) * static_cast<size_t>(d.size()));
  return V;
}

// A (m, 3) array of integer vertex indices as int32 (refused when a value does not fit).
Triangles to_triangles(const py::handle& h, const char* name) {
  const py::array a = as_array(h, name, "an (m, 3) array of integers");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + " must have shape (m, 3), got " + shape_of(a));
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + " must hold integers, got dtype " +
                          std::string(py::str(a.dtype())));
  const auto d = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  Triangles F(d.shape(0), 3);
  const int64_t* p = d.data();
  for (ssize_t i = 0; i < d.size(); ++i) {
    if (p[i] < 0 || p[i] > INT32_MAX)
      throw py::value_error(std::string(name) + ": vertex index " + std::to_string(p[i]) +
                            " out of range");
    F.data()[i] = static_cast<int32_t>(p[i]);
  }
  return F;
}

// A checked mesh from V, F (require_valid's message as ValueError).
TriMesh to_mesh(const py::handle& V, const py::handle& F, const char* v_name = "V",
                const char* f_name = "F") {
  TriMesh m{to_positions(V, v_name), to_triangles(F, f_name)};
  require_valid(m);
  return m;
}

// One real number per vertex (NaN and inf are values: colorize and the pictures have a rule).
std::vector<double> to_values(const py::handle& h, Eigen::Index n, const std::string& name) {
  const py::array a = as_array(h, name, "a 1-D array of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(name + " must hold real numbers, got dtype " +
                          std::string(py::str(a.dtype())));
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!d || d.ndim() != 1 || (n >= 0 && d.shape(0) != n))
    throw py::value_error(name + " must be a 1-D array of " +
                          (n >= 0 ? std::to_string(n) + " values (one per vertex)" : "numbers") +
                          ", got shape " + shape_of(a));
  return {d.data(), d.data() + d.size()};
}

// Moves an Eigen vector into a numpy array without copying its data.
py::array_t<double> to_numpy(Eigen::VectorXd&& v) {
  auto* owned = new Eigen::VectorXd(std::move(v));
  py::capsule free_it(owned, [](void* p) { delete static_cast<Eigen::VectorXd*>(p); });
  return py::array_t<double>({owned->size()}, {sizeof(double)}, owned->data(), free_it);
}

py::array_t<double> to_numpy(Positions&& V) {
  auto* owned = new Positions(std::move(V));
  py::capsule free_it(owned, [](void* p) { delete static_cast<Positions*>(p); });
  return py::array_t<double>({owned->rows(), Eigen::Index{3}}, {3 * sizeof(double), sizeof(double)},
                             owned->data(), free_it);
}

py::array_t<int32_t> to_numpy(Triangles&& F) {
  auto* owned = new Triangles(std::move(F));
  py::capsule free_it(owned, [](void* p) { delete static_cast<Triangles*>(p); });
  return py::array_t<int32_t>({owned->rows(), Eigen::Index{3}},
                              {3 * sizeof(int32_t), sizeof(int32_t)}, owned->data(), free_it);
}

py::tuple mesh_tuple(TriMesh&& m) {
  return py::make_tuple(to_numpy(std::move(m.V)), to_numpy(std::move(m.F)));
}

// The CLI's JSON "roughness" object (core/stats.h summarize) as a dict, in the same order.
py::dict stats_of(const Eigen::VectorXd& v) {
  const Summary s = summarize(span_of(v));
  py::dict d;
  if (s.count == 0) return d;
  d["min"] = s.min;
  d["max"] = s.max;
  d["mean"] = s.mean;
  d["median"] = s.median;
  d["p90"] = s.p90;
  d["p99"] = s.p99;
  d["zero_fraction"] = s.zero_fraction;
  if (s.non_finite > 0) d["non_finite"] = s.non_finite;
  return d;
}

// ------------------------------------------------------------------------ options

// A Python value as the text a field of a table reads (core/fields.h): numbers exactly,
// flags as true/false, names as they are; None: not given.
template <class O>
std::optional<std::string> field_text(const Field<O>& f, const py::handle& v) {
  const std::string name(f.name);
  // None means "not given" for the two keywords whose absence means something (the radius
  // rule: resolve_radius_rule); anywhere else it is refused as a wrong type.
  if (v.is_none() && (f.name == "radius_rule" || f.name == "curvature_radius")) return std::nullopt;
  if (f.type == FieldType::Flag) return std::string(as_bool(v, name) ? "true" : "false");
  if (f.type == FieldType::Choice) return as_str(v, name);
  if (f.type == FieldType::Integer) return std::to_string(as_int(v, name));
  return detail::exact_number(as_double(v, name));
}

// A field's value in `o` as Python has it: a name, True/False, an int or a float.
template <class O>
py::object field_value(const Field<O>& f, const O& o) {
  switch (f.type) {
    case FieldType::Choice:
      return py::str(f.show(o));
    case FieldType::Flag:
      return py::bool_(f.number(o) != 0);
    case FieldType::Integer:
      return py::int_(static_cast<long long>(f.number(o)));
    case FieldType::Real:
      break;
  }
  return py::float_(f.number(o));
}
// The default of a field: its value in a value-initialised O (no default is typed here).
template <class O>
py::object field_default(const Field<O>& f) {
  return field_value(f, O{});
}

using Names = std::initializer_list<std::string_view>;
template <class O>
bool keyword_of(const Field<O>& f, Names except) {
  return std::find(except.begin(), except.end(), f.name) == except.end();
}

// The keywords that a function takes from O's field table (every field but `except`), read by
// the table as the CLI reads its options (range, names; field_text for the Python types):
// each one found in `left` is set on `o` and removed from `left`.
template <class O>
void take_keywords(py::dict& left, O& o, Names except = {}) {
  for (const Field<O>& f : fields_of<O>()) {
    const py::str key(std::string(f.name));
    if (!keyword_of(f, except) || !left.contains(key)) continue;
    const std::optional<std::string> text = field_text(f, left[key]);
    if (!text) throw py::type_error(std::string(f.name) + " must not be None");
    f.set(o, *text, f.name);
    PyDict_DelItem(left.ptr(), key.ptr());
  }
}
// A copy of a call's keywords, which take_keywords empties (py::dict(kwargs) would be the
// same dict, not a copy).
py::dict copy_of(const py::kwargs& kwargs) {
  PyObject* copy = PyDict_Copy(kwargs.ptr());
  if (!copy) throw py::error_already_set();
  return py::reinterpret_steal<py::dict>(copy);
}
// A keyword that no table took: Python's own TypeError.
void no_keywords_left(const py::dict& left, const char* function) {
  for (const auto& [key, value] : left)
    throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                         std::string(py::str(key)) + "'");
}

// The docstring lines of O's keywords: "name: help [default X, range R] (unit)", one per
// field, from the table (what --help prints for the CLI's spelling; a flag's default too).
template <class O>
std::string keyword_doc(Names except = {}) {
  std::string out;
  for (const Field<O>& f : fields_of<O>())
    if (keyword_of(f, except))
      out += std::string(f.name) + ": " + describe(f) +
             (f.type == FieldType::Flag
                  ? " [default " + std::string(f.number(O{}) != 0 ? "True" : "False") + "]"
                  : "") +
             (f.unit.empty() ? "" : " (" + std::string(f.unit) + ")") + "\n";
  return out;
}

// The roughness keywords (every field of the table but scale, which takes a list or 'auto',
// and auto_scale, which scale='auto' sets) found in `left`, removed from it, read by the
// library's one reader (read_roughness_options: the field table's ranges, and
// resolve_radius_rule: a radius alone means 'fixed'; None for radius_rule or curvature_radius
// is "not given"). The scale is set by the caller.
inline const Names kNotRoughnessKeywords = {"scale", "auto_scale"};
RoughnessOptions take_roughness_keywords(py::dict& left) {
  py::dict given;
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    const py::str key(std::string(f.name));
    if (!keyword_of(f, kNotRoughnessKeywords) || !left.contains(key)) continue;
    given[key] = left[key];
    PyDict_DelItem(left.ptr(), key.ptr());
  }
  return read_roughness_options(
      [&](const Field<RoughnessOptions>& f) -> std::optional<std::string> {
        const py::str key(std::string(f.name));
        if (!given.contains(key)) return std::nullopt;
        return field_text(f, given[key]);
      },
      [](const Field<RoughnessOptions>& f) { return std::string(f.name); });
}

// A docstring built at import (keyword_doc), kept for the life of the module.
const char* keep(std::string doc) {
  static std::deque<std::string> docs;
  return docs.emplace_back(std::move(doc)).c_str();
}

// O's field table as Python sees it: dicts of name, option (the CLI's spelling, '' when the
// library's only), type, unit, lo, hi, open_lo, open_hi, default, choices and help.
template <class O>
py::list table_of(Names except = {}) {
  const char* kTypes[] = {"real", "integer", "flag", "choice"};
  py::list table;
  for (const Field<O>& f : fields_of<O>()) {
    if (!keyword_of(f, except)) continue;
    py::dict d;
    d["name"] = std::string(f.name), d["option"] = std::string(f.option);
    d["type"] = kTypes[static_cast<int>(f.type)];
    d["unit"] = std::string(f.unit), d["lo"] = f.lo, d["hi"] = f.hi;
    d["open_lo"] = f.open_lo, d["open_hi"] = f.open_hi, d["default"] = field_default(f);
    d["choices"] = f.type == FieldType::Choice ? f.choices() : std::string();
    d["help"] = describe(f);
    table.append(d);
  }
  return table;
}

std::string strip(std::string text) {
  while (!text.empty() && text.front() == ' ') text.erase(text.begin());
  return text;
}

// Sets the options named in `named` ({"smoothing.lambda": 0.5, "path": "proxy", ...}, the JSON
// keys of the field table, roughness_option_fields()) on `o`: every option that can change a
// map reaches batch and Dask without a keyword of its own. ValueError for an unknown name or a
// value out of the table's range.
void set_named_options(RoughnessOptions& o, const py::dict& named) {
  for (const auto& [key, value] : named) {
    const std::string k = as_str(key, "options key");
    const Field<RoughnessOptions>* f = find_keyed<RoughnessOptions>(k);
    if (!f) {
      std::string all;
      for (const Field<RoughnessOptions>& g : fields_of<RoughnessOptions>())
        all += (all.empty() ? "" : ", ") + std::string(g.json_key());
      throw py::value_error("options: no option '" + k + "' (the options are " + all + ")");
    }
    const std::optional<std::string> text = field_text(*f, value);
    if (!text) throw py::type_error(k + " must not be None");
    f->set(o, *text, k);
  }
}

// The process thread setting for one call (restored on return, also on error). The count is
// checked by the library (validate_threads, as the CLI's --threads) before anything changes.
struct ThreadScope {
  int previous;
  ThreadScope(int threads, const char* what) : previous(thread_count()) {
    validate_threads(threads, what);
    if (threads > 0) set_thread_count(threads);
  }
  // Never throws: `previous` is a count set_thread_count() took, or the default.
  ~ThreadScope() { set_thread_count(previous); }
};

struct PyRoughness {
  py::array_t<double> roughness, kmax, kav, kmax_smoothed, kav_smoothed;
  double curvature_radius = 0, mean_edge = 0, flipped_faces_fraction = 0, max_displacement = 0;
  double scale = 0;  ///< the eps used, fraction of L
  bool scale_auto = false, windows_below_ring = false;
  std::string path;  ///< "exact" or "proxy", the path that ran
  py::dict stats, timings;
  // What to_dict() prints (the run record): the options, the map's own JSON and field name,
  // the threads, and the mesh (held, not copied: its report is made when asked for).
  RoughnessOptions options;
  runs::RunRecord::Map map;
  int threads = 0;
  py::object V, F;
};

PyRoughness to_python(Roughness&& r, std::string field, py::object V, py::object F) {
  PyRoughness out;
  out.options = r.options;
  out.map = {std::move(field), to_json(r), to_json(r.timings, r.path)};
  out.threads = thread_count();
  out.V = std::move(V);
  out.F = std::move(F);
  out.stats = stats_of(r.roughness);
  out.timings["curvature"] = r.timings.curvature;
  out.timings["smoothing"] = r.timings.smoothing;
  out.timings["windows"] = r.timings.windows;
  out.timings["total"] = r.timings.total;
  if (r.path == RoughnessPath::Proxy) {  // its own stages, as in the CLI's JSON
    out.timings["proxy_build"] = r.timings.proxy_build;
    out.timings["proxy_transfer"] = r.timings.proxy_transfer;
  }
  out.roughness = to_numpy(std::move(r.roughness));
  out.kmax = to_numpy(std::move(r.k_max));
  out.kav = to_numpy(std::move(r.kav));
  out.kmax_smoothed = to_numpy(std::move(r.k_max_smoothed));
  out.kav_smoothed = to_numpy(std::move(r.kav_smoothed));
  out.curvature_radius = r.curvature_radius;
  out.scale = r.scale;
  out.scale_auto = r.scale_auto;
  out.mean_edge = r.mean_edge;
  out.windows_below_ring = r.windows_below_ring;
  out.flipped_faces_fraction = r.flipped_faces_fraction;
  out.max_displacement = r.max_displacement;
  out.path = roughness_path_name(r.path);
  return out;
}

struct PyCurvature {
  py::array_t<double> kmin, kmax;
  double radius = 0;
};

struct PyComparison {
  std::string metric;
  double value = 0;
  py::array_t<double> local;
  py::dict details;
};

}  // namespace

PYBIND11_MODULE(_asperity, m) {
  m.doc() =
      "asperity: local roughness of triangle meshes (Lavoue 2009), its rivals, MSDM/MSDM2, "
      "a roughness-adaptive codec and pictures. Meshes are (V, F): V float64 (n, 3), F int32 "
      "(m, 3). Lengths are fractions of L, the largest side of the bounding box, unless "
      "named *_absolute.";
  m.attr("__version__") = ASPERITY_VERSION;

  static py::exception<InvalidInput> invalid(m, "InvalidInput", PyExc_ValueError);
  static py::exception<FormatError> format(m, "FormatError", PyExc_ValueError);
  static py::exception<IoError> io(m, "IoError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      invalid(e.what());
    } catch (const FormatError& e) {
      format(e.what());
    } catch (const IoError& e) {
      io(e.what());
    } catch (const py::cast_error& e) {
      // A conversion left to pybind11 (its default is RuntimeError): a wrong type.
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });

  const RoughnessOptions rd;
  const RenderOptions gd;

  // Every field of RoughnessOptions' table with its default (a value-initialised struct), and
  // the tables themselves (name, CLI option, type, unit, range, help) for tests and tools.
  py::dict defaults;
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>())
    defaults[py::str(std::string(f.name))] = field_default(f);
  defaults["threads"] = 0;  // all cores (the process setting)
  m.attr("roughness_defaults") = defaults;
  m.attr("roughness_fields") = table_of<RoughnessOptions>();
  // The keywords of each function that takes its options from a table, by function.
  py::dict tables;
  tables["roughness"] = table_of<RoughnessOptions>(kNotRoughnessKeywords);
  tables["curvature"] = table_of<CurvatureOptions>();
  tables["compare"] = table_of<CompareOptions>();
  tables["compress"] = table_of<CodecOptions>();
  tables["render"] = table_of<RenderOptions>();
  py::list batch_table = table_of<runs::BatchOptions>();
  for (const py::handle f : table_of<RoughnessOptions>(kNotRoughnessKeywords))
    batch_table.append(f);
  tables["batch"] = batch_table;
  tables["batch_mesh"] = table_of<RoughnessOptions>(kNotRoughnessKeywords);
  m.attr("option_fields") = tables;

  py::class_<PyRoughness>(m, "Roughness", "Per-vertex fields of a roughness map (1/L).")
      .def_readonly("roughness", &PyRoughness::roughness, "R(v) >= 0, 1/L")
      .def_readonly("kmax", &PyRoughness::kmax, "largest absolute curvature, 1/L")
      .def_readonly("kav", &PyRoughness::kav, "mean kmax over the window of radius 2 eps")
      .def_readonly("kmax_smoothed", &PyRoughness::kmax_smoothed)
      .def_readonly("kav_smoothed", &PyRoughness::kav_smoothed)
      .def_readonly("curvature_radius", &PyRoughness::curvature_radius, "rho, fraction of L")
      .def_readonly("scale", &PyRoughness::scale, "the eps used, fraction of L")
      .def_readonly("scale_auto", &PyRoughness::scale_auto, "True when scale='auto' chose it")
      .def_readonly("mean_edge", &PyRoughness::mean_edge, "fraction of L")
      .def_readonly("windows_below_ring", &PyRoughness::windows_below_ring,
                    "mean edge > 2 eps: sharp edges may read as rough")
      .def_readonly("flipped_faces_fraction", &PyRoughness::flipped_faces_fraction)
      .def_readonly("max_displacement", &PyRoughness::max_displacement, "fraction of L")
      .def_readonly("stats", &PyRoughness::stats, "min, max, mean, median, p90, p99, zero_fraction")
      .def_readonly("timings", &PyRoughness::timings, "seconds per stage")
      .def_readonly("path", &PyRoughness::path, "'exact' or 'proxy': the path that ran")
      .def(
          "to_dict",
          [](const PyRoughness& r, const py::object& input) {
            runs::RunRecord rec;
            if (!input.is_none()) rec.input = runs::describe_input(as_path(input, "input"));
            rec.mesh = analyze(to_mesh(r.V, r.F));
            rec.options = r.options;
            rec.maps.push_back(r.map);
            rec.total_seconds = r.timings["total"].cast<double>();
            rec.threads = r.threads;
            rec.peak_rss_bytes = peak_rss_bytes();
            return py::module_::import("json").attr("loads")(runs::to_json(rec).str());
          },
          py::arg("input") = py::none(),
          "The run record of this map, the schema of `asperity roughness --json`, batch and "
          "Dask (docs/run-record.md). input: the mesh file it was read from, for the record's "
          "input block (path, bytes, fnv1a64); None leaves it out.")
      .def("__repr__", [](const PyRoughness& r) {
        const auto max = r.stats.contains("max") ? py::str(r.stats["max"]) : py::str("-");
        return "<asperity.Roughness " + std::to_string(r.roughness.size()) + " vertices, eps " +
               detail::format_number(r.scale) + " L, rho " +
               detail::format_number(r.curvature_radius) + " L, max " + max.cast<std::string>() +
               " 1/L, " + r.path + ">";
      });

  py::class_<PyCurvature>(m, "Curvature", "Principal curvatures, inverse input units.")
      .def_readonly("kmin", &PyCurvature::kmin)
      .def_readonly("kmax", &PyCurvature::kmax)
      .def_readonly("radius", &PyCurvature::radius, "ball radius used, input units")
      .def("__repr__", [](const PyCurvature& c) {
        return "<asperity.Curvature " + std::to_string(c.kmax.size()) + " vertices, radius " +
               detail::format_number(c.radius) + " (input units)>";
      });

  py::class_<PyComparison>(m, "Comparison", "A distance between two meshes.")
      .def_readonly("metric", &PyComparison::metric)
      .def_readonly("value", &PyComparison::value)
      .def_readonly("local", &PyComparison::local, "per vertex of the test mesh")
      .def_readonly("details", &PyComparison::details)
      .def("__float__", [](const PyComparison& c) { return c.value; })
      .def("__repr__", [](const PyComparison& c) {
        // %g, not to_string's fixed 6 decimals: a distance of 1e-9 L would print as 0.000000.
        return "<asperity.Comparison " + c.metric + " " + detail::format_number(c.value) + ">";
      });

  m.def(
      "read_mesh",
      [](const py::object& path_arg) {
        const std::string path = as_path(path_arg, "path");
        TriMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = read_mesh(path);
        }
        return mesh_tuple(std::move(mesh));
      },
      py::arg("path"),
      "Reads an OFF, PLY, OBJ or STL file. Returns (V float64 (n, 3), F int32 (m, 3)). "
      "Raises OSError (cannot read) or ValueError (malformed).");

  // Exact tiles on disk (asperity/tiles/tiles.h), the steps that asperity.tiles runs locally
  // or as Dask tasks.
  m.def(
      "tile_split",
      [](const py::object& input, const py::object& directory, double scale, int tiles,
         int64_t tile_vertices, double displacement, double width, bool fix_boundary) {
        const std::string in = as_path(input, "input"), dir = as_path(directory, "directory");
        RoughnessOptions o;
        o.scale = scale;
        o.smoothing.fix_boundary = fix_boundary;
        tiles::TileOptions to;
        to.tiles = tiles;
        to.core_vertices = tile_vertices;
        to.displacement = displacement;
        to.width = width;
        py::gil_scoped_release release;
        return tiles::split_to_directory(in, dir, o, to);
      },
      py::arg("input"), py::arg("directory"), py::arg("scale") = RoughnessOptions{}.scale,
      py::arg("tiles") = 0, py::arg("tile_vertices") = tiles::TileOptions{}.core_vertices,
      py::arg("displacement") = -1.0, py::arg("width") = 0.0, py::arg("fix_boundary") = false,
      "Writes the exact tiles of a mesh file and a manifest into a directory; returns the "
      "tile count.");
  m.def(
      "tile_run",
      [](const py::object& directory, int tile) {
        const std::string dir = as_path(directory, "directory");
        py::gil_scoped_release release;
        return tiles::run_tile_file(dir, tile);
      },
      py::arg("directory"), py::arg("tile"),
      "Computes one tile unless its result exists; True when it computed.");
  m.def(
      "tile_stitch",
      [](const py::object& directory, const py::object& output) {
        const std::string dir = as_path(directory, "directory"), out = as_path(output, "output");
        py::gil_scoped_release release;
        tiles::stitch_directory(dir, out);
      },
      py::arg("directory"), py::arg("output"),
      "Writes the tiles' map in input order (.csv: the bytes of `roughness --csv`, or .ply).");
  m.def(
      "tile_count", [](const py::object& d) { return tiles::tile_count(as_path(d, "directory")); },
      py::arg("directory"));

  m.def(
      "read_fields",
      [](const py::object& path_arg) {
        const std::string path = as_path(path_arg, "path");
        MeshWithFields in;
        {
          py::gil_scoped_release release;
          in = read_mesh_with_fields(path);
        }
        py::dict fields;
        for (VertexField& f : in.fields)
          fields[py::str(f.name)] =
              py::array_t<double>(static_cast<ssize_t>(f.values.size()), f.values.data());
        return py::make_tuple(to_numpy(std::move(in.mesh.V)), to_numpy(std::move(in.mesh.F)),
                              fields);
      },
      py::arg("path"),
      "Like read_mesh, plus a dict of the PLY's scalar vertex properties (roughness, "
      "quality, ...) as float64 arrays.");

  m.def(
      "write_mesh",
      [](const py::object& path_arg, const py::object& V, const py::object& F) {
        const std::string path = as_path(path_arg, "path");
        const TriMesh mesh{to_positions(V, "V"), to_triangles(F, "F")};
        py::gil_scoped_release release;
        write_mesh(path, mesh);
      },
      py::arg("path"), py::arg("V"), py::arg("F"),
      "Writes .off, .obj, .ply or .stl (by extension), atomically.");

  m.def(
      "colorize",
      [](const py::object& values, const py::object& colormap) {
        const std::vector<double> v = to_values(values, -1, "values");
        ColorOptions o;
        o.map = parse_colormap(as_str(colormap, "colormap"));
        const std::vector<Rgb> c = colorize(v, o);
        py::array_t<uint8_t> out({static_cast<ssize_t>(c.size()), ssize_t{3}});
        if (!c.empty()) std::memcpy(out.mutable_data(), c.data(), 3 * c.size());
        return out;
      },
      py::arg("values"), py::arg("colormap") = "viridis",
      "uint8 (n, 3) colours over the 1st-99th percentiles of the finite values, as asperity's "
      "PLY outputs; NaN and +-inf are magenta (255, 0, 255).");

  // write_ply and write_vtk: the same arguments, checked once.
  const auto write_map = [](bool vtk, const py::object& path_arg, const py::object& V,
                            const py::object& F, const py::object& fields, const py::object& colors,
                            const py::object& units, const py::object& scales) {
    const std::string path = as_path(path_arg, "path");
    const TriMesh mesh{to_positions(V, "V"), to_triangles(F, "F")};
    if (!py::isinstance<py::dict>(fields))
      throw py::type_error("fields must be a dict {name: values}, got " + type_name(fields));
    if (!py::isinstance<py::dict>(units))
      throw py::type_error("units must be a dict {name: unit}, got " + type_name(units));
    if (!py::isinstance<py::dict>(scales))
      throw py::type_error("scales must be a dict {name: eps}, got " + type_name(scales));
    std::vector<std::string> names;
    std::vector<std::vector<double>> values;
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(fields)) {
      names.push_back(as_str(k, "fields: a key"));
      values.push_back(to_values(v, mesh.V.rows(), "fields['" + names.back() + "']"));
    }
    std::vector<Rgb> rgb;
    if (!colors.is_none()) {
      // Whole numbers in [0, 255] of any integer or float dtype; nothing is wrapped or
      // rounded into a colour silently.
      const py::array a = as_array(colors, "colors", "an (n, 3) array of integers");
      const char kind = a.dtype().kind();
      if (a.ndim() != 2 || a.shape(0) != mesh.V.rows() || a.shape(1) != 3 ||
          (kind != 'i' && kind != 'u' && kind != 'f'))
        throw py::value_error(
            "colors must be (n, 3) integers in [0, 255], one row per vertex, "
            "got shape " +
            shape_of(a) + " of dtype " + std::string(py::str(a.dtype())));
      const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
      rgb.resize(static_cast<size_t>(c.shape(0)));
      for (size_t i = 0; i < 3 * rgb.size(); ++i) {
        const double x = c.data()[i];
        if (!(x >= 0 && x <= 255 && x == std::floor(x)))
          throw py::value_error("colors must be whole numbers in [0, 255], got " +
                                detail::format_number(x) + " at row " + std::to_string(i / 3));
        rgb[i / 3][i % 3] = static_cast<uint8_t>(x);
      }
    }
    std::vector<std::string> unit(names.size());
    for (const auto& [k, u] : py::reinterpret_borrow<py::dict>(units)) {
      const std::string key = as_str(k, "units: a key");
      const auto it = std::find(names.begin(), names.end(), key);
      if (it == names.end()) throw py::value_error("units: '" + key + "' is not a field");
      unit[static_cast<size_t>(it - names.begin())] = as_str(u, "units['" + key + "']");
    }
    std::vector<double> scale(names.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& [k, e] : py::reinterpret_borrow<py::dict>(scales)) {
      const std::string key = as_str(k, "scales: a key");
      const auto it = std::find(names.begin(), names.end(), key);
      if (it == names.end()) throw py::value_error("scales: '" + key + "' is not a field");
      const double x = as_double(e, "scales['" + key + "']");
      if (!(std::isfinite(x) && x > 0))
        throw py::value_error("scales['" + key + "'] must be a positive finite eps, got " +
                              detail::format_number(x));
      scale[static_cast<size_t>(it - names.begin())] = x;
    }
    std::vector<ScalarField> sf;
    for (size_t i = 0; i < names.size(); ++i)
      sf.push_back({names[i], values[i], unit[i], scale[i]});
    py::gil_scoped_release release;
    if (vtk) {
      write_vtk(path, mesh, sf, rgb);
    } else {
      write_ply(path, mesh, sf, rgb);
    }
  };
  m.def(
      "write_ply",
      [write_map](const py::object& path, const py::object& V, const py::object& F,
                  const py::object& fields, const py::object& colors, const py::object& units,
                  const py::object& scales) {
        write_map(false, path, V, F, fields, colors, units, scales);
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("fields") = py::dict(),
      py::arg("colors") = py::none(), py::arg("units") = py::dict(), py::arg("scales") = py::dict(),
      "Binary PLY with float vertex properties from `fields` ({name: array}), optional "
      "(n, 3) colours (whole numbers in [0, 255]), the units of fields ({name: '1/L'}, "
      "header lines `comment unit NAME UNIT`) and the eps of roughness maps ({name: 0.01}, "
      "lines `comment scale NAME E`, which render and report caption them with), written "
      "atomically (as asperity roughness writes it: its maps are in 1/L).");

  m.def(
      "write_vtk",
      [write_map](const py::object& path, const py::object& V, const py::object& F,
                  const py::object& fields, const py::object& colors) {
        write_map(true, path, V, F, fields, colors, py::dict(), py::dict());
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("fields") = py::dict(),
      py::arg("colors") = py::none(),
      "Legacy VTK (4.2, binary) for ParaView and VisIt, whose PLY readers drop every field: "
      "triangles, the fields as point-data SCALARS, the colours as COLOR_SCALARS 'RGB', written "
      "atomically (as asperity roughness --vtk writes it).");

  m.def(
      "roughness",
      [](const py::object& V, const py::object& F, const py::object& scale,
         const py::object& threads_arg, const py::kwargs& kwargs) {
        const TriMesh mesh = to_mesh(V, F);
        // scale: a number, "auto" (suggest_scale: the finest eps whose windows hold the
        // 1-ring of 95 % of the vertices), or a list of numbers (one map each, sharing the
        // order, the adjacency and, where rho repeats, the curvature: a list comes back).
        // It takes several types, so a wrong one is a ValueError naming them.
        const bool automatic = py::isinstance<py::str>(scale);
        if (automatic && scale.cast<std::string>() != "auto")
          throw py::value_error(
              "scale must be a number in [1e-06, 0.25], 'auto' or a list of "
              "numbers, got '" +
              scale.cast<std::string>() + "'");
        const bool several = py::isinstance<py::list>(scale) || py::isinstance<py::tuple>(scale);
        std::vector<double> scales;
        auto number = [](const py::handle& e, const std::string& name) {
          try {
            return as_double(e, name);
          } catch (const py::type_error&) {
            throw py::value_error(name +
                                  ": scale must be a number in [1e-06, 0.25], 'auto' or "
                                  "a list of numbers, got " +
                                  type_name(e));
          }
        };
        if (several) scales = as_list<double>(scale, "scale", number);
        py::dict left = copy_of(kwargs);
        RoughnessOptions o = take_roughness_keywords(left);
        no_keywords_left(left, "roughness");
        if (!automatic && !several) o.scale = number(scale, "scale");
        o.auto_scale = automatic;
        const int threads = as_int(threads_arg, "threads");
        validate_threads(threads, "roughness");
        if (several) {
          for (const double e : scales) validate_scale(e);
        } else {
          validate(o);
        }
        std::vector<Roughness> maps;
        {
          py::gil_scoped_release release;
          const ThreadScope scope(threads, "roughness");
          if (several)
            maps = compute_roughness(mesh, o, scales);
          else
            maps.push_back(compute_roughness(mesh, o));
        }
        py::list results;
        for (size_t k = 0; k < maps.size(); ++k) {
          std::string field = "roughness" + runs::map_suffix(maps, k);
          PyRoughness one = to_python(std::move(maps[k]), std::move(field), V, F);
          if (threads > 0) one.threads = threads;  // the call's own count (restored since)
          results.append(std::move(one));
        }
        return several ? py::object(results) : results[0];
      },
      py::arg("V"), py::arg("F"), py::arg("scale") = rd.scale, py::arg("threads") = 0,
      keep(R"(Lavoue 2009 local roughness R(v) = max(0, kav(v) - kav(v_s)), in 1/L.

scale: eps, fraction of L, in [1e-6, 0.25]: smoothing window eps, kav window 2 eps; or 'auto':
  the finest eps whose windows hold the 1-ring of 95 % of the vertices (.scale tells it); or a
  list of eps: a list of results, each equal to its own call, computed together (one spatial
  order and adjacency; one curvature of the original where rho repeats).
threads: 0 = all cores, at most 1024; the result does not depend on it.
The other keywords are the options of the field table (roughness_fields, the CLI's options);
radius_rule and curvature_radius may be None (not given): a curvature_radius alone means
radius_rule 'fixed', as on the command line:
)" + keyword_doc<RoughnessOptions>(kNotRoughnessKeywords) +
           R"(Numbers may be Python or numpy scalars; a value out of range raises ValueError.)"));

  m.def(
      "estimate",
      [](const py::object& V, const py::object& F, const py::object& method,
         const py::object& threads_arg) {
        const TriMesh mesh = to_mesh(V, F);
        const RoughnessMethod which = parse_method(as_str(method, "method"));
        const int threads = as_int(threads_arg, "threads");
        validate_threads(threads, "estimate");
        Eigen::VectorXd r;
        {
          py::gil_scoped_release release;
          const ThreadScope scope(threads, "estimate");
          r = estimate_roughness(mesh, which);
        }
        return to_numpy(std::move(r));
      },
      py::arg("V"), py::arg("F"), py::arg("method"), py::arg("threads") = 0,
      "Per-vertex values of a roughness estimator: lavoue2009 (default options), gl, m1, m2, "
      "curvature-variance or fmpd (docs/estimators.md).");

  m.def(
      "curvature",
      [](const py::object& V, const py::object& F, const py::object& threads_arg,
         const py::kwargs& kwargs) {
        const TriMesh mesh = to_mesh(V, F);
        CurvatureOptions o;
        py::dict left = copy_of(kwargs);
        take_keywords(left, o);
        no_keywords_left(left, "curvature");
        o.directions = false;
        const int threads = as_int(threads_arg, "threads");
        validate_threads(threads, "curvature");
        validate(o);
        Curvature c;
        {
          py::gil_scoped_release release;
          const ThreadScope scope(threads, "curvature");
          c = compute_curvature(mesh, build_adjacency(mesh), o);
        }
        PyCurvature out;
        out.radius = c.radius;
        out.kmin = to_numpy(std::move(c.k_min));
        out.kmax = to_numpy(std::move(c.k_max));
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("threads") = 0,
      keep("Normal-cycle principal curvatures over a ball (inverse input units), as `asperity "
           "curvature`. threads: 0 = all cores, at most 1024. The keywords (the field table of "
           "the CLI's options):\n" +
           keyword_doc<CurvatureOptions>()));

  m.def(
      "compare",
      [](const py::object& V, const py::object& F, const py::object& V2, const py::object& F2,
         const py::object& threads_arg, const py::kwargs& kwargs) {
        const TriMesh ref = to_mesh(V, F), test = to_mesh(V2, F2, "V2", "F2");
        CompareOptions o;
        py::dict left = copy_of(kwargs);
        take_keywords(left, o);
        no_keywords_left(left, "compare");
        const std::string metric(name_of(o.metric));
        validate(o);
        const int threads = as_int(threads_arg, "threads");
        validate_threads(threads, "compare");
        Comparison c;
        {
          py::gil_scoped_release release;
          const ThreadScope scope(threads, "compare");
          c = compare_meshes(ref, test, o);
        }
        PyComparison out;
        out.metric = metric;
        out.value = c.value;
        if (o.metric == MeshMetric::Msdm2) {
          out.details["test_to_reference"] = c.test_to_reference;
          out.details["reference_to_test"] = c.reference_to_test;
        } else if (c.is_distance()) {
          out.details["reference_to_test"] = c.reference_to_test;
          out.details["test_to_reference"] = c.test_to_reference;
        }
        out.local = to_numpy(std::move(c.local));
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("V2"), py::arg("F2"), py::arg("threads") = 0,
      keep("Distance from the reference (V, F) to the test (V2, F2), as `asperity compare`: "
           "msdm (same connectivity) and msdm2 in [0, 1); rms and hausdorff surface distances in "
           "units of L. 0 for identical meshes. float(result) is the value; result.local is per "
           "vertex of the test mesh. threads: 0 = all cores, at most 1024. The keywords (the "
           "field table of the CLI's options):\n" +
           keyword_doc<CompareOptions>()));

  const runs::BatchOptions bd;
  // The options of batch and batch_mesh, as `asperity batch` takes them, checked by the
  // library (runs::validate) with the CLI's ranges.
  auto batch_options = [](const py::object& output_dir, const py::object& scales_arg,
                          const py::object& threads, const py::object& named,
                          const py::kwargs& kwargs, bool jobs) {
    runs::BatchOptions o;
    o.output_dir = as_path(output_dir, "output_dir");
    py::dict left = copy_of(kwargs);
    if (jobs) take_keywords(left, o);
    o.roughness = take_roughness_keywords(left);
    no_keywords_left(left, jobs ? "batch" : "batch_mesh");
    if (!named.is_none()) {
      if (!py::isinstance<py::dict>(named))
        throw py::type_error("options must be a dict of option names to values, got " +
                             type_name(named));
      const py::dict d = named.cast<py::dict>();
      if (d.contains("scale") || d.contains("auto_scale"))
        throw py::value_error("options: the scales of a batch are scales=, not options");
      set_named_options(o.roughness, d);
    }
    o.scales = as_list<double>(scales_arg, "scales", as_double);
    // The library reads no scale as "the default scale"; here scales= is that default, so
    // an empty list is a mistake, not a request for 0.01.
    if (o.scales.empty()) throw py::value_error("batch: scales must hold at least one scale");
    o.roughness.scale = o.scales[0];  // as `asperity batch`
    o.threads = as_int(threads, "threads");
    runs::validate(o);
    return o;
  };
  // A BatchMesh as a dict of plain values (picklable: Dask sends it from worker to client).
  auto mesh_dict = [](const runs::BatchMesh& mesh) {
    py::dict d;
    d["input"] = mesh.input;
    d["name"] = mesh.name;
    d["status"] = std::string(runs::batch_status_name(mesh.status));
    d["error"] = mesh.error;
    d["seconds"] = mesh.seconds;
    d["vertices"] = mesh.vertices;
    d["faces"] = mesh.faces;
    py::list per_scale;
    for (const runs::BatchScale& x : mesh.scales) {
      py::dict e;
      e["scale"] = x.scale;
      e["max"] = x.max;
      e["mean"] = x.mean;
      e["p99"] = x.p99;
      per_scale.append(e);
    }
    d["scales"] = per_scale;
    d["summary_row"] = mesh.summary_row;
    d["summary_line"] = mesh.summary_line;
    return d;
  };
  m.def(
      "batch",
      [=](const py::object& inputs_arg, const py::object& output_dir, const py::object& scales,
          const py::object& threads, const py::object& named, const py::kwargs& kwargs) {
        const std::vector<std::string> inputs = as_list<std::string>(inputs_arg, "inputs", as_path);
        if (inputs.empty()) throw py::value_error("batch: no input mesh");
        const runs::BatchOptions o =
            batch_options(output_dir, scales, threads, named, kwargs, true);
        runs::BatchResult r;
        {
          py::gil_scoped_release release;
          r = runs::run_batch(inputs, o);
        }
        py::list out;
        for (const runs::BatchMesh& mesh : r.meshes) out.append(mesh_dict(mesh));
        return out;
      },
      py::arg("inputs"), py::arg("output_dir"), py::arg("scales") = std::vector<double>{rd.scale},
      py::arg("threads") = bd.threads, py::arg("options") = py::none(),
      keep(
          R"(The roughness maps of many mesh files into output_dir, as `asperity batch`: NAME.ply and
NAME.json per mesh, summary.csv and summary.jsonl; a mesh that fails is reported and the
others go on; meshes done by an earlier run with the same options and input are skipped.

Returns one dict per input, in order: input, name, status ('ok', 'skipped' or 'failed'),
error, seconds, vertices, faces, scales (a list of {scale, max, mean, p99}), summary_row and
summary_line (what write_batch_summaries writes).
scales: a non-empty list of distinct eps in [1e-6, 0.25]; threads: 0 = all cores, at most
1024. options: {name: value} with the names of roughness_option_fields() ("smoothing.lambda",
"proxy.edge", ...; not scale or auto_scale, which scales= gives), applied after the keywords.
The other keywords are the field tables' (`asperity batch`'s options), the roughness ones as
in roughness():
)" + keyword_doc<runs::BatchOptions>() +
          keyword_doc<RoughnessOptions>(kNotRoughnessKeywords)));

  m.def(
      "batch_mesh",
      [=](const py::object& input_arg, const py::object& name_arg, const py::object& output_dir,
          const py::object& scales, const py::object& threads, const py::object& named,
          const py::kwargs& kwargs) {
        const std::string input = as_path(input_arg, "input");
        const std::string name = as_str(name_arg, "name");
        const runs::BatchOptions o =
            batch_options(output_dir, scales, threads, named, kwargs, false);
        runs::BatchMesh r;
        {
          py::gil_scoped_release release;
          r = runs::run_batch_mesh(input, name, o);
        }
        return mesh_dict(r);
      },
      py::arg("input"), py::arg("name"), py::arg("output_dir"),
      py::arg("scales") = std::vector<double>{rd.scale}, py::arg("threads") = bd.threads,
      py::arg("options") = py::none(),
      "One mesh of batch(), the library's own step (asperity.dask_batch runs it on its "
      "workers): skipped when its record matches, otherwise computed with `threads` threads "
      "(0 = all cores) and written to output_dir/NAME.ply, NAME.json and its record. name: "
      "its NAME among all the inputs (batch_names). Returns the dict of one mesh of batch(); "
      "a failure is status 'failed', not an exception. The keywords are batch()'s but jobs.");

  m.def(
      "write_batch_summaries",
      [=](const std::string& output_dir, const std::vector<py::dict>& meshes,
          const std::vector<double>& scales) {
        runs::BatchOptions o;
        o.output_dir = output_dir;
        o.scales = scales;
        std::vector<runs::BatchMesh> all;
        for (const py::dict& d : meshes) {
          runs::BatchMesh mesh;
          mesh.input = py::cast<std::string>(d["input"]);
          mesh.name = py::cast<std::string>(d["name"]);
          const auto status = py::cast<std::string>(d["status"]);
          bool known = false;
          for (const auto s :
               {runs::BatchStatus::Ok, runs::BatchStatus::Skipped, runs::BatchStatus::Failed})
            if (runs::batch_status_name(s) == status) mesh.status = s, known = true;
          if (!known) throw py::value_error("status must be ok, skipped or failed");
          mesh.error = py::cast<std::string>(d["error"]);
          mesh.seconds = py::cast<double>(d["seconds"]);
          mesh.summary_row = py::cast<std::string>(d["summary_row"]);
          mesh.summary_line = py::cast<std::string>(d["summary_line"]);
          all.push_back(std::move(mesh));
        }
        py::gil_scoped_release release;
        return runs::write_batch_summaries(o, all);
      },
      py::arg("output_dir"), py::arg("meshes"), py::arg("scales") = std::vector<double>{rd.scale},
      "Writes output_dir/summary.csv and summary.jsonl of `meshes` (dicts of batch_mesh, in "
      "input order), as batch() does. Returns the path of summary.csv.");

  m.def(
      "roughness_option_fields",
      [] {
        py::list out;
        const RoughnessOptions fresh;
        const char* kTypes[] = {"float", "int", "bool", "choice"};
        for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
          py::dict d;
          d["name"] = std::string(f.json_key());
          d["type"] = kTypes[static_cast<int>(f.type)];
          d["default"] = field_default(f);
          if (f.type == FieldType::Choice) {
            py::list choices;
            for (const std::string& c : split_list(f.choices(), ',')) choices.append(strip(c));
            d["choices"] = choices;
          }
          out.append(d);
        }
        return out;
      },
      "Every option that can change a map (the field table, roughness/option_fields.h: the JSON "
      "'parameters' and the batch fingerprint), in order: dicts of name ('smoothing.lambda', ...), "
      "type ('float', "
      "'int', 'bool' or 'choice'), default and, for a choice, choices. The names are those of "
      "batch(options=...) and batch_mesh(options=...).");

  m.def("batch_names", &runs::mesh_names, py::arg("inputs"),
        "NAME of each input of a batch: its file name without extension, other characters than "
        "letters, digits, '-' and '_' as '_', made unique with _2, _3, ...");

  m.def(
      "compress",
      [](const py::object& V, const py::object& F, const py::object& threads,
         const py::object& target, const py::kwargs& kwargs) {
        const TriMesh mesh = to_mesh(V, F);
        CodecOptions o;
        py::dict left = copy_of(kwargs);
        take_keywords(left, o);
        no_keywords_left(left, "compress");
        // The table's rule for rough_bits, as the CLI applies it: its default is lowered to
        // bits when only bits is given.
        if (!kwargs.contains("rough_bits")) o.rough_bits = std::min(o.rough_bits, o.bits);
        o.threads = as_int(threads, "threads");
        validate(o);
        std::optional<CompressionTarget> goal;
        if (!target.is_none()) {  // {"msdm2": 0.05}: one metric and its bound
          if (!py::isinstance<py::dict>(target) || py::len(target) != 1)
            throw InvalidInput("target must be a dict of one entry, e.g. {\"msdm2\": 0.05}");
          const auto item = *py::reinterpret_borrow<py::dict>(target).begin();
          char value[32];
          std::snprintf(value, sizeof value, "%.17g", as_double(item.second, "target"));
          goal = parse_target(as_str(item.first, "target's metric") + "=" + value);
        }
        std::vector<uint8_t> bytes;
        {
          py::gil_scoped_release release;
          bytes = goal ? compress_to_target(mesh, *goal, o).stream : encode_mesh(mesh, o);
        }
        return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      },
      py::arg("V"), py::arg("F"), py::arg("threads") = 0, py::arg("target") = py::none(),
      keep("Encodes a mesh as an .asp stream (bytes), as `asperity compress`. threads: 0 = all "
           "cores, at most 1024. target: {\"msdm2\": E}, {\"max-error\": E} or {\"rms\": E} "
           "(errors in units of L), as `compress --target`: the smallest stream whose decoded "
           "mesh meets it (mode, bits and rough_bits are then chosen, not taken); ValueError "
           "naming the best reached when unreachable. The keywords (the field table of the "
           "CLI's options):\n" +
           keyword_doc<CodecOptions>()));

  m.def(
      "decompress",
      [](const py::object& blob) {
        if (!py::isinstance<py::bytes>(blob) && !PyByteArray_Check(blob.ptr()))
          throw py::type_error("blob must be bytes, got " + type_name(blob));
        const std::string data =
            py::isinstance<py::bytes>(blob)
                ? std::string(py::reinterpret_borrow<py::bytes>(blob))
                : std::string(PyByteArray_AsString(blob.ptr()),
                              static_cast<size_t>(PyByteArray_Size(blob.ptr())));
        TriMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = decode_mesh({reinterpret_cast<const uint8_t*>(data.data()), data.size()});
        }
        return mesh_tuple(std::move(mesh));
      },
      py::arg("blob"), "Decodes an .asp stream. Returns (V, F); ValueError on a bad stream.");

  m.def(
      "render",
      [](const py::object& path_arg, const py::object& V, const py::object& F,
         const py::object& values, const py::object& field, const py::object& views,
         const py::object& range, const py::object& title, const py::object& scale,
         const py::object& unit, const py::object& name, const py::kwargs& kwargs) {
        const std::string path = as_path(path_arg, "path");
        // The picture is a PNG whatever the name says: a name that says otherwise is refused,
        // as the CLI refuses it.
        if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
          throw py::value_error("render: output '" + path + "' must end in .png");
        const TriMesh mesh = to_mesh(V, F);
        RenderOptions o;
        o.field = as_str(field, "field");
        // A Roughness result gives its field's values and its eps; all its fields are in 1/L.
        // Otherwise the unit is the CLI's for the field's name, and the caption the CLI's.
        py::object data = values;
        double eps = scale.is_none() ? std::nan("") : as_double(scale, "scale");
        if (!scale.is_none() && !(std::isfinite(eps) && eps > 0))
          throw py::value_error(
              "render: scale must be the map's eps, a finite number > 0 "
              "(fraction of L), or None; got " +
              detail::format_number(eps));
        o.unit = field_unit(o.field);
        if (py::isinstance<PyRoughness>(values)) {
          constexpr std::string_view kMaps[] = {"roughness", "kmax", "kav", "kmax_smoothed",
                                                "kav_smoothed"};
          if (std::find(std::begin(kMaps), std::end(kMaps), o.field) == std::end(kMaps))
            throw py::value_error("render: a Roughness has no field '" + o.field +
                                  "' (roughness, kmax, kav, kmax_smoothed, kav_smoothed)");
          data = values.attr(o.field.c_str());
          if (scale.is_none()) eps = values.cast<const PyRoughness&>().scale;
          o.unit = "1/L";
        }
        if (!unit.is_none()) o.unit = as_str(unit, "unit");
        const std::vector<double> v = to_values(data, mesh.V.rows(), "values");
        // A str is one view or the CLI's comma list; a list holds names.
        std::vector<std::string> names;
        if (py::isinstance<py::str>(views)) {
          const std::string text = views.cast<std::string>();
          for (size_t at = 0; at <= text.size();) {
            const size_t comma = std::min(text.find(',', at), text.size());
            names.push_back(text.substr(at, comma - at));
            at = comma + 1;
          }
        } else {
          names = as_list<std::string>(views, "views", as_str);
        }
        o.views = parse_views(names);
        py::dict left = copy_of(kwargs);
        take_keywords(left, o);
        no_keywords_left(left, "render");
        if (!range.is_none()) {
          if (!(py::isinstance<py::list>(range) || py::isinstance<py::tuple>(range)) ||
              py::len(range) != 2)
            throw py::value_error(
                "range must be None or (low, high), got " +
                (py::isinstance<py::list>(range) || py::isinstance<py::tuple>(range)
                     ? "a " + type_name(range) + " of " + std::to_string(py::len(range)) + " items"
                     : type_name(range)));
          o.range_low = as_double(range[py::int_(0)], "range[0]");
          o.range_high = as_double(range[py::int_(1)], "range[1]");
          // NaN would mean "the percentile" to the library: here both ends are given.
          if (!std::isfinite(o.range_low) || !std::isfinite(o.range_high))
            throw py::value_error("range must be finite (low, high)");
        }
        o.title = title.is_none() ? default_title(as_str(name, "name"), o.field, eps)
                                  : as_str(title, "title");
        validate(o);
        py::gil_scoped_release release;
        write_png(path, render_field(mesh, v, o));
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("values"), py::arg("field") = gd.field,
      py::arg("views") = std::vector<std::string>{"front"}, py::arg("range") = py::none(),
      py::arg("title") = py::none(), py::arg("scale") = py::none(), py::arg("unit") = py::none(),
      py::arg("name") = "",
      keep("Writes a PNG picture (path must end in .png) of per-vertex `values` (as `asperity "
           "render`): views from front, back, left, right, top, bottom, iso, or 'all' alone; "
           "range (low, high) with low < high, or None for the 1st-99th percentiles of the "
           "finite values (NaN and inf are drawn magenta). values: an array, or a Roughness "
           "result (its `field`, captioned with its eps). title None: the CLI's caption, "
           "'NAME: FIELD, eps = E L' (name: the input's file name, left out when empty; scale: "
           "the map's eps, left out when None). unit None: the CLI's (1/L for roughness, kav, "
           "quality and every field of a Roughness). The keywords (the field table of the "
           "CLI's options; --size WxH there):\n" +
           keyword_doc<RenderOptions>()));
}
