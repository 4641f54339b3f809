// The Python module cpmsim._core: the C++ library behind the package cpmsim (python/cpmsim).
// Names follow the C++ API; numbers and dictionary keys follow the CLI's JSON (io/json.hpp).
#include <string>

#include <fmt/format.h>

#include "common.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/version.hpp"

namespace cpmsim::python {

namespace {

// cpmsim.InputError, a ValueError carrying the key of the input at fault (InputError::key).
PyObject* g_input_error = nullptr;

}  // namespace

py::object json_to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const nlohmann::json& e : j) l.append(json_to_python(e));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = json_to_python(it.value());
      return std::move(d);
    }
    default:
      throw InputError("a JSON value of an unexpected type");
  }
}

std::size_t state_count(const DoubleArray& a, const char* name, bool& single) {
  if (a.ndim() == 1 && a.shape(0) == 3) {
    single = true;
    return 1;
  }
  if (a.ndim() == 2 && a.shape(1) == 3) {
    single = false;
    return static_cast<std::size_t>(a.shape(0));
  }
  std::string shape;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i > 0 ? ", " : "") + std::to_string(a.shape(i));
  if (a.ndim() == 1) shape += ",";
  throw InputError(fmt::format("{}: an array of shape ({}): expected (3,) or (N, 3)", name, shape),
                   name);
}

void check_same_shape(const DoubleArray& a, const char* name, std::size_t n, bool single) {
  bool s = false;
  const std::size_t count = state_count(a, name, s);
  if (s != single || count != n) {
    throw InputError(fmt::format("{}: {} state(s) of shape {}, expected the shape of q ({})", name,
                                 count, s ? "(3,)" : "(N, 3)",
                                 single ? std::string("(3,)") : fmt::format("({}, 3)", n)),
                     name);
  }
}

DoubleArray new_state_array(std::size_t n, bool single, bool matrix) {
  const auto N = static_cast<py::ssize_t>(n);
  if (matrix) return single ? DoubleArray({3, 3}) : DoubleArray({N, py::ssize_t{3}, py::ssize_t{3}});
  return single ? DoubleArray({3}) : DoubleArray({N, py::ssize_t{3}});
}

}  // namespace cpmsim::python

PYBIND11_MODULE(_core, m) {
  namespace cp = cpmsim::python;
  namespace py = pybind11;
  m.doc() = "cpmsim's C++ core: kinematics, dynamics, scenarios, the closed loop and the studies "
            "of the 3-PRRR Cartesian Parallel Manipulator. Import the package cpmsim instead.";
  cp::g_input_error = PyErr_NewExceptionWithDoc(
      "cpmsim.InputError",
      "Invalid input (scenario text or file, keys, arguments): a ValueError whose message is the "
      "CLI's and whose .key is the dotted name of the input at fault ('robot.m4'; '' if none).",
      PyExc_ValueError, nullptr);
  PyObject_SetAttrString(cp::g_input_error, "key", py::str("").ptr());
  m.add_object("InputError", py::handle(cp::g_input_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cpmsim::InputError& e) {
      py::object exc = py::reinterpret_steal<py::object>(
          PyObject_CallFunction(cp::g_input_error, "s", e.what()));
      if (!exc) return;  // the call failed and set its own error
      exc.attr("key") = py::str(e.key());
      PyErr_SetObject(cp::g_input_error, exc.ptr());
    }
  });
  m.attr("__version__") = cpmsim::version();  // cpmsim --version's
  cp::bind_model(m);
  cp::bind_simulation(m);
  cp::bind_studies(m);
  cp::bind_sweeps(m);
}
