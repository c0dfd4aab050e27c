// The message of the error a call throws, for tests of what users are told.
#pragma once

#include <string>

namespace g0lab::test {

// what() of the Error that `call` throws, or "" when it returns.
template <class Error, class Call> std::string message_of(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

} // namespace g0lab::test
