#include <dextrack/dt_physics.h>

#include <catch2/catch.hpp>
#include <algorithm>

#include "core/adapters/hand.hpp"
#include "core/adapters/host_callbacks.hpp"
#include "core/common/error.hpp"
#include "core/host/plugin_host.hpp"
#include "test_support.hpp"

namespace {

const dt::Refusal* refusal_of(const dt::PluginHost& host, const std::string& file) {
  for (const auto& r : host.refusals())
    if (r.path.filename() == file) return &r;
  return nullptr;
}

}  // namespace

TEST_CASE("the build tree's plugins load with their versions, ABI and capabilities", "[host]") {
  const dt::PluginHost& host = dt::test::host();
  const auto mujoco = host.get("dextrack.physics.mujoco", DT_KIND_PHYSICS);
  CHECK(mujoco->version == "1.0.0");
  CHECK(dt::abi_text(mujoco->abi_version) == "1.9");
  CHECK(mujoco->has(DT_PHYSICS_CAP_CONTACTS | DT_PHYSICS_CAP_SAVE_RESTORE));
  CHECK(dt::capability_names(DT_KIND_PHYSICS, mujoco->capabilities).find("save_restore") != std::string::npos);
  const auto allegro = host.get("dextrack.hand.allegro", DT_KIND_HAND);
  CHECK(allegro->kind == DT_KIND_HAND);
  CHECK(host.refusals().empty());
}

TEST_CASE("broken plugins are each refused with the reason, and the rest still load", "[host]") {
  dt::PluginHost host;
  host.load_from({DEXTRACK_FIXTURE_DIR});

  REQUIRE(host.find("dextrack.test.good_hand") != nullptr);

  const auto* abi = refusal_of(host, "libfixture_wrong_abi.so");
  REQUIRE(abi != nullptr);
  CHECK_THAT(abi->reason, Catch::Contains("built for ABI 2.0") && Catch::Contains("speaks ABI 1.0 to 1.9"));

  const auto* missing = refusal_of(host, "libfixture_missing_function.so");
  REQUIRE(missing != nullptr);
  CHECK(missing->name == "dextrack.test.missing_function");
  CHECK_THAT(missing->reason, Catch::Contains("lacks required function") && Catch::Contains("step"));

  const auto* throws = refusal_of(host, "libfixture_throws.so");
  REQUIRE(throws != nullptr);
  CHECK_THAT(throws->reason, Catch::Contains("threw an exception") && Catch::Contains("fixture: negotiate throws"));

  const auto* dup = refusal_of(host, "libfixture_duplicate_b.so");
  REQUIRE(dup != nullptr);
  CHECK_THAT(dup->reason, Catch::Contains("duplicate plugin name 'dextrack.test.duplicate'") &&
                              Catch::Contains("libfixture_duplicate_a.so"));
  CHECK(host.find("dextrack.test.duplicate")->version == "1.0.0");  // the first one stays

  const auto* text = refusal_of(host, "libnot_a_library.so");
  REQUIRE(text != nullptr);
  CHECK_THAT(text->reason, Catch::Contains("not a loadable shared library"));

  const auto* name = refusal_of(host, "libfixture_bad_name.so");
  REQUIRE(name != nullptr);
  CHECK_THAT(name->reason, Catch::Contains("not a dotted"));

  CHECK(host.refusals().size() == 6);
  CHECK(host.plugins().size() == 4);  // good_hand, the first duplicate and the two broken hands
}

TEST_CASE("asking for a refused, unknown or wrong-kind plugin names what was found", "[host]") {
  dt::PluginHost host;
  host.load_from({DEXTRACK_FIXTURE_DIR});
  CHECK_THROWS_WITH(host.get("dextrack.test.missing_function", DT_KIND_PHYSICS),
                    Catch::Contains("was refused") && Catch::Contains("step"));
  CHECK_THROWS_WITH(host.get("dextrack.physics.nope", DT_KIND_PHYSICS), Catch::Contains("unknown physics plugin"));
  CHECK_THROWS_WITH(host.get("dextrack.test.good_hand", DT_KIND_PHYSICS),
                    Catch::Contains("is a hand plugin, not a physics plugin"));
}

TEST_CASE("a plugin's library stays loaded while anything made from it lives", "[host]") {
  std::shared_ptr<const dt::Plugin> plugin;
  {
    dt::PluginHost host;
    host.load_from({DEXTRACK_FIXTURE_DIR});
    plugin = host.find("dextrack.test.good_hand");
  }  // the host is gone; the plugin record still holds the library
  REQUIRE(plugin != nullptr);
  const dt::HandDescription hand = dt::describe_hand(plugin);
  CHECK(hand.finger_joints == std::vector<std::string>{"j0"});
  CHECK(hand.dof_count() == 7);
}

TEST_CASE("a search directory that does not exist is skipped, the same library is loaded once", "[host]") {
  dt::PluginHost host;
  host.load_from({"/nonexistent/dextrack", DEXTRACK_FIXTURE_DIR, DEXTRACK_FIXTURE_DIR});
  CHECK(host.plugins().size() == 4);
  CHECK(host.refusals().size() == 6);
}

TEST_CASE("a hand whose description lies about its arrays is refused by name, nothing read through it", "[host]") {
  dt::PluginHost host;
  host.load_from({DEXTRACK_FIXTURE_DIR});
  CHECK_THROWS_WITH(dt::describe_hand(host.get("dextrack.test.null_tips_hand", DT_KIND_HAND)),
                    Catch::Contains("dextrack.test.null_tips_hand: hand description: fingertips is null with 3 elements"));
  CHECK_THROWS_WITH(dt::describe_hand(host.get("dextrack.test.huge_count_hand", DT_KIND_HAND)),
                    Catch::Contains("finger_joints: 1000000000 elements (at most 64)"));
}

TEST_CASE("libraries that crash, abort or exit while loading are refused in a child, by library and signal", "[host]") {
  dt::PluginHost host;
  host.search({DEXTRACK_CRASH_FIXTURE_DIR, DEXTRACK_FIXTURE_DIR});
  const dt::PluginHost::Listing listing = host.probe();
  const auto reason = [&](const std::string& file) {
    for (const dt::Refusal& r : listing.refusals)
      if (r.path.filename() == file) return r.reason;
    return std::string("(not refused)");
  };
  CHECK_THAT(reason("libcrash_segfault.so"), Catch::Contains("crashed while loading: signal 11 (SIGSEGV)"));
  CHECK_THAT(reason("libcrash_abort.so"), Catch::Contains("crashed while loading: signal 6 (SIGABRT)"));
  CHECK_THAT(reason("libcrash_exit.so"), Catch::Contains("exited with status 0 while loading"));
  CHECK_THAT(reason("libcrash_static_throw.so"), Catch::Contains("crashed while loading: signal 6 (SIGABRT)"));
  CHECK_THAT(reason("libfixture_wrong_abi.so"), Catch::Contains("built for ABI 2.0"));  // the child's refusals too
  CHECK_THAT(reason("libfixture_duplicate_b.so"), Catch::Contains("duplicate plugin name"));
  CHECK(listing.plugins.size() == 4);  // good_hand, the first duplicate, the two broken hands
  CHECK(host.plugins().empty());  // probing loaded nothing here
  // A lookup by a name no file name claims probes the others and loads only the one declaring it.
  REQUIRE(host.find("dextrack.test.good_hand") != nullptr);
  CHECK(host.plugins().size() == 1);
  CHECK_THROWS_WITH(host.get("dextrack.test.no_such_hand", DT_KIND_HAND),
                    Catch::Contains("unknown hand plugin 'dextrack.test.no_such_hand'") &&
                        Catch::Contains("dextrack.test.good_hand"));
}

TEST_CASE("a lookup loads the library its file name claims, and no other", "[host]") {
  dt::PluginHost host;
  host.search(dt::PluginHost::default_search_path());
  REQUIRE(host.find("dextrack.hand.allegro") != nullptr);
  REQUIRE(host.find("dextrack.perception.udp") != nullptr);  // libdextrack_perception.so holds two
  std::vector<std::string> files;
  for (const auto& p : host.plugins()) files.push_back(p->path.filename().string());
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  CHECK(files == std::vector<std::string>{"libdextrack_hand_allegro.so", "libdextrack_perception.so"});
}

TEST_CASE("the host's callbacks follow the ABI the plugin was built for (1.9: a dt_status)", "[plugin]") {
  dt::Plugin old_plugin, new_plugin;
  old_plugin.abi_version = DT_MAKE_VERSION(1, 8);
  new_plugin.abi_version = DT_MAKE_VERSION(1, 9);
  std::string bytes;
  CHECK(dt::string_writer(old_plugin)(&bytes, "ab", 2) == 1);
  CHECK(dt::string_writer(new_plugin)(&bytes, "cd", 2) == DT_OK);
  CHECK(bytes == "abcd");
}

TEST_CASE("an adapter refuses a plugin of another kind by name", "[host]") {
  const auto mujoco = dt::test::host().get("dextrack.physics.mujoco", DT_KIND_PHYSICS);
  CHECK_THROWS_WITH(dt::describe_hand(mujoco), Catch::Contains("plugin 'dextrack.physics.mujoco' is a physics plugin, not "
                                                               "a hand plugin"));
  CHECK_THROWS_WITH(dt::describe_hand(nullptr), Catch::Contains("no hand plugin given"));
}
