#include <dextrack/dt_hand.h>
#include <dextrack/physics_sdk.hpp>
#include <dextrack/sdk.hpp>

#include <catch2/catch.hpp>
#include <cstddef>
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

TEST_CASE("a geom's collision filter: the host's bits, or the rule for an older host's geom", "[sdk]") {
  namespace sdk = dt::sdk;
  const auto touch = [](sdk::CollisionFilter a, sdk::CollisionFilter b) { return (a.category & b.mask) && (b.category & a.mask); };
  const sdk::CollisionFilter hand = sdk::default_collision_filter(DT_COLLISION_HAND, false),
                             object = sdk::default_collision_filter(DT_COLLISION_OBJECT, false),
                             table = sdk::default_collision_filter(DT_COLLISION_TABLE, false),
                             self = sdk::default_collision_filter(DT_COLLISION_HAND, true);
  CHECK(touch(hand, object));
  CHECK(touch(hand, table));
  CHECK(touch(object, table));
  CHECK_FALSE(touch(hand, hand));
  CHECK(touch(self, self));
  CHECK_FALSE(touch(table, table));
  CHECK_THROWS_WITH(sdk::default_collision_filter(9, false), "geom with unknown collision group 9");
  dt_geom g{};
  g.struct_size = sizeof(dt_geom);
  g.struct_version = DT_GEOM_VERSION;
  g.collision_group = DT_COLLISION_HAND;
  g.collision_category = 1u << 7, g.collision_mask = 1u << 9;  // the host's, whatever the group says
  CHECK(sdk::collision_filter(g, false).category == 1u << 7);
  CHECK(sdk::collision_filter(g, false).mask == 1u << 9);
  dt_geom v1 = dt::sdk::element<dt_geom>(&g, offsetof(dt_geom, collision_category), 0);  // a 1.7 host's
  v1.struct_size = static_cast<uint32_t>(offsetof(dt_geom, collision_category));
  v1.struct_version = 1;
  CHECK(sdk::collision_filter(v1, true).category == self.category);
  CHECK(sdk::collision_filter(v1, true).mask == self.mask);
}

TEST_CASE("host callbacks keep the negotiated convention: a dt_status from ABI 1.9, nonzero = ok before", "[sdk]") {
  const uint32_t saved = dt::sdk::host_abi();
  std::string received;
  // What a 1.8 host passes (nonzero = go on) and what a 1.9 host passes (DT_OK = go on).
  const dt_write_fn old_ok = [](void*, const void*, uint64_t) -> int32_t { return 1; };
  const dt_write_fn old_refuses = [](void*, const void*, uint64_t) -> int32_t { return 0; };
  const dt_write_fn new_ok = [](void* c, const void* d, uint64_t n) -> int32_t {
    static_cast<std::string*>(c)->append(static_cast<const char*>(d), n);
    return DT_OK;
  };
  const dt_write_fn new_refuses = [](void*, const void*, uint64_t) -> int32_t { return DT_ERROR_GENERIC; };

  dt_negotiate_request request{};
  request.struct_size = sizeof(request);
  request.struct_version = DT_NEGOTIATE_REQUEST_VERSION;
  request.host_abi_min = DT_MAKE_VERSION(1, 0);
  dt_negotiate_response response{};
  response.struct_size = sizeof(response);
  request.host_abi_max = DT_MAKE_VERSION(1, 8);
  REQUIRE(dt::sdk::negotiate(&request, &response, nullptr, 0) == DT_OK);
  CHECK_NOTHROW(dt::sdk::write_state(old_ok, nullptr, "state"));
  CHECK_THROWS(dt::sdk::write_state(old_refuses, nullptr, "state"));

  request.host_abi_max = DT_MAKE_VERSION(1, 9);
  REQUIRE(dt::sdk::negotiate(&request, &response, nullptr, 0) == DT_OK);
  CHECK_NOTHROW(dt::sdk::write_state(new_ok, &received, "state"));
  CHECK(received == "state");
  CHECK_THROWS(dt::sdk::write_state(new_refuses, nullptr, "state"));
  CHECK_THROWS(dt::sdk::write_state(old_ok, nullptr, "state"));  // 1 is an error status now
  dt::sdk::host_abi() = saved;
}
