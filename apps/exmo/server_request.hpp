// What every route of `exmo serve` shares: reading a request's body and its fields as the files
// read theirs (quantities with units, known keys, presets only), naming the field at fault in each
// error (its key path from the body's root), and the JSON of error answers and of the fixture.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "exmo/exmo.hpp"

namespace exmo::app {

//! An answer other than 200 that no input error gives, with its message and, when the input is at
//! fault, its kind (the sample cap: Limit).
struct HttpError : std::runtime_error {
  HttpError(int status, const std::string& message, std::optional<ErrorKind> kind = std::nullopt)
      : std::runtime_error(message), status(status), kind(kind) {}
  int status;
  std::optional<ErrorKind> kind;
};

//! Every error answer: {"error": {message, kind, key, line}}; kind null when the input is not at
//! fault (an unknown route, exmo's own error), key null when no key is named, line null when the
//! line is not known.
nlohmann::json error_json(const std::string& message, std::optional<ErrorKind> kind = std::nullopt,
                          const ErrorContext& context = {});

//! A field of the request at fault: its key path from the body's root (`levers.t[2]`).
[[noreturn]] void fail(ErrorKind kind, std::string key, const std::string& message);

//! Runs `call`, and gives an exmo::Error it throws the key path it has in the request: `key` when
//! the library named none (a query's input), or its own key under `prefix` (a program's keys under
//! `program`).
template <class Call>
auto keyed(std::string_view key, std::string_view prefix, Call&& call) -> decltype(call()) {
  try {
    return call();
  } catch (const Error& error) {
    ErrorContext context = error.context();
    if (context.key.empty()) {
      context.key = std::string(key);
    } else if (!prefix.empty()) {
      context.key = std::string(prefix) + "." + context.key;
    }
    if (context.key == error.key()) throw;
    throw Error(error.kind(), error.what(), std::move(context));
  }
}
//! The library's errors for an input that is one field of the request.
template <class Call>
auto at_field(std::string_view key, Call&& call) -> decltype(call()) {
  return keyed(key, {}, std::forward<Call>(call));
}
//! The library's errors for the request's program: its keys under `program`.
template <class Call>
auto in_program(Call&& call) -> decltype(call()) {
  return keyed({}, "program", std::forward<Call>(call));
}

//! How deep a request body may nest arrays and objects. What reads a body after the parser
//! recurses (the dump of a program and its reading as YAML, the check for non-finite numbers), so
//! the depth is checked on the text before anything builds a value from it.
inline constexpr std::size_t max_json_depth{64};

//! `value` as JSON text; a string that is not UTF-8 (a path from a URL) has its bad bytes
//! replaced, so that an answer can always be written.
std::string json_text(const nlohmann::json& value);

//! The request body: a JSON object, in UTF-8, nested at most max_json_depth deep, with finite
//! numbers only (`1e999` is refused naming its key).
nlohmann::json parse_body(const std::string& text);
//! The body's keys (or the keys of its map at `prefix`) must all be known, and the required ones
//! present, as in the files.
void expect_keys(const nlohmann::json& body, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, std::string_view prefix = {});
//! A number in SI, or a string with a unit ("2650 mm"), as in the files; `key` names it.
double quantity(const nlohmann::json& value, const std::string& key, Dimension dimension);
std::vector<double> quantities(const nlohmann::json& value, const std::string& key,
                               std::size_t count, Dimension dimension);
Vec3 triple(const nlohmann::json& value, const std::string& key, Dimension dimension);
//! The machine a request names: a preset (one of preset_names()), never a file (a request must not
//! make the server read files of its choosing). `key` is its key path, `label` how the message
//! names it.
std::string preset_name(const nlohmann::json& value, const std::string& key,
                        const std::string& label);
//! The body's `machine`, a preset; `exact` when it names none.
Kinematics machine_of(const nlohmann::json& body);

//! `value` rounded to `digits` decimals, for answers that need no more.
double rounded(double value, int digits);
//! Every pin of the fixture at `joints`, for the desk to draw the bodies, cylinders and linkage.
nlohmann::json fixture_at(const Kinematics& kinematics, const Vec3& joints);
//! A pose answer (fk, ik) with the fixture at its joints.
nlohmann::json with_fixture(nlohmann::json pose, const Kinematics& kinematics);

}  // namespace exmo::app
