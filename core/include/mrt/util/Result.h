#pragma once

#include <optional>
#include <string>
#include <utility>

namespace mrt {

/// An expected failure a user can act on (bad file, stale cache): a message, never a crash.
struct Error {
    std::string message;
};

/// Either a value or an Error; the return type of every operation that can fail on user input.
template <typename T> class Result {
public:
    Result(T value) : m_value(std::move(value)) {}
    Result(Error error) : m_error(std::move(error)) {}

    bool ok() const { return m_value.has_value(); }
    explicit operator bool() const { return ok(); }
    T& value() { return *m_value; }
    const T& value() const { return *m_value; }
    T& operator*() { return *m_value; }
    const T& operator*() const { return *m_value; }
    T* operator->() { return &*m_value; }
    const T* operator->() const { return &*m_value; }
    const std::string& error() const { return m_error.message; }

private:
    std::optional<T> m_value;
    Error m_error;
};

/// Result of an operation that returns nothing on success.
class Status {
public:
    Status() = default;
    Status(Error error) : m_failed(true), m_error(std::move(error)) {}
    bool ok() const { return !m_failed; }
    explicit operator bool() const { return ok(); }
    const std::string& error() const { return m_error.message; }

private:
    bool m_failed = false;
    Error m_error;
};

} // namespace mrt
