#pragma once
// Exceptions that cross the plugin boundary.
#include <stdexcept>
#include <string>

namespace trident {

// Base of every Trident error.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Bad configuration or input; `where` names the file and field (e.g. "site.json: /tracker/rate_hz").
class ConfigError : public Error {
public:
    ConfigError(std::string where, const std::string& what)
        : Error(where.empty() ? what : where + ": " + what), where_(std::move(where)) {}
    const std::string& where() const noexcept { return where_; }

private:
    std::string where_;
};

// Two transforms composed whose frames do not chain.
class FrameMismatchError : public Error {
public:
    using Error::Error;
};

// A device failed while running.
class DeviceError : public Error {
public:
    using Error::Error;
};

}  // namespace trident
