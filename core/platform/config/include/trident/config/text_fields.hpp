#pragma once
// Tokenising of the small text formats (CSV point lists, pose files): trimming, splitting and
// whole-token numbers, with the quoting used in error messages.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trident::config {

// Without leading and trailing white space (including the '\r' of CRLF files).
std::string_view trim(std::string_view s);

// Without a '#' comment, trimmed.
std::string_view withoutComment(std::string_view line);

// A whole token as a double, an optional leading '+' allowed; "nan" and "inf" parse, so that callers
// can report them as such. Anything else, or trailing characters, gives nullopt.
std::optional<double> parseNumber(std::string_view token);

// Comma-separated fields, each trimmed; an empty line gives one empty field.
std::vector<std::string_view> splitComma(std::string_view s);

// Runs of non-space characters.
std::vector<std::string_view> splitWhitespace(std::string_view s);

// 'token' for an error message, cut to 40 characters.
std::string quoted(std::string_view token);

}  // namespace trident::config
