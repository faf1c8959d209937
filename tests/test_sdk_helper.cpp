#include <dextrack/dt_hand.h>
#include <dextrack/sdk.hpp>

#include <catch2/catch.hpp>
#include <new>

TEST_CASE("the SDK guard turns exceptions into statuses with the message kept", "[sdk]") {
  CHECK(dt::sdk::guard([] {}) == DT_OK);
  CHECK(dt::sdk::guard([] { throw dt::sdk::Error(DT_ERROR_NUMERIC, "diverged"); }) == DT_ERROR_NUMERIC);
  CHECK(std::string(dt::sdk::last_error()) == "diverged");
  CHECK(dt::sdk::guard([] { throw std::bad_alloc(); }) == DT_ERROR_OUT_OF_MEMORY);
  CHECK(dt::sdk::guard([] { throw std::runtime_error("plain"); }) == DT_ERROR_GENERIC);
  CHECK(std::string(dt::sdk::last_error()) == "plain");
  CHECK(dt::sdk::guard([] { throw 42; }) == DT_ERROR_GENERIC);
}

TEST_CASE("size-prefixed structs from an older producer are read with the missing tail zeroed", "[sdk]") {
  dt_joint_gains full = dt::sdk::init_struct<dt_joint_gains>(DT_JOINT_GAINS_VERSION);
  full.kp = 3;
  full.frictionloss = 7;
  // Pretend the producer knew only the fields up to kd.
  full.struct_size = static_cast<uint32_t>(offsetof(dt_joint_gains, kd) + sizeof(double));
  const dt_joint_gains read = dt::sdk::read_struct(&full);
  CHECK(read.kp == 3);
  CHECK(read.frictionloss == 0);
}

TEST_CASE("negotiation refuses a host whose ABI range excludes the plugin's major", "[sdk]") {
  dt_negotiate_request request{sizeof(request), DT_NEGOTIATE_REQUEST_VERSION, DT_MAKE_VERSION(2, 0),
                               DT_MAKE_VERSION(3, 0), nullptr};
  dt_negotiate_response response{};
  response.struct_size = sizeof(response);
  CHECK(dt::sdk::negotiate(&request, &response, nullptr, 0) == DT_ERROR_ABI);
  CHECK(response.error != nullptr);
}
