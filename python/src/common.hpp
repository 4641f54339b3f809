#pragma once
/// \file common.hpp
/// What the binding files of the Python module cpmsim._core share: the conversion of the
/// library's JSON forms (io/json.hpp) to Python objects, and the shapes of state arrays.

#include <cstddef>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace cpmsim::python {

namespace py = pybind11;

/// Float64 arrays, C order; other dtypes and layouts are converted on the way in.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A JSON value as the Python object json.loads would give for its text: dict, list, str, int,
/// float (the same double), bool, None.
py::object json_to_python(const nlohmann::json& j);

/// A Python value as the text of a TOML value: bool, int, float (the shortest text that reads
/// back to the same double), str, a sequence (array) or a dict (inline table) of these. Throws
/// InputError (key `key`) for anything else.
std::string toml_literal(const py::handle& v, const std::string& key);

/// The number of states in an array of shape (3,) (one: returns 0 and sets single) or (N, 3)
/// (returns N). Throws InputError (key `name`) for any other shape.
std::size_t state_count(const DoubleArray& a, const char* name, bool& single);

/// Checks that `a` has the shape of the first argument (single or N states).
void check_same_shape(const DoubleArray& a, const char* name, std::size_t n, bool single);

/// A new float64 array of shape (3,) or (N, 3), or with `matrix` (3, 3) or (N, 3, 3).
DoubleArray new_state_array(std::size_t n, bool single, bool matrix = false);

void bind_model(py::module_& m);
void bind_simulation(py::module_& m);
void bind_studies(py::module_& m);
void bind_sweeps(py::module_& m);

}  // namespace cpmsim::python
