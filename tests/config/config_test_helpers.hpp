// Shared by the config tests: catch a LocatedError and look at where and what.
#pragma once

#include <functional>
#include <string>

#include <catch2/catch.hpp>

#include "host/config/node.hpp"

namespace colearn::test {

/// Runs `action`, which must throw a LocatedError, and returns it (the test fails otherwise).
inline host::config::LocatedError located_error(const std::function<void()>& action) {
  try {
    action();
  } catch (const host::config::LocatedError& e) {
    return e;
  } catch (const std::exception& e) {
    FAIL("expected a LocatedError, got another exception: " << e.what());
  }
  FAIL("expected a LocatedError, nothing was thrown");
  throw std::logic_error("unreachable");
}

}  // namespace colearn::test
