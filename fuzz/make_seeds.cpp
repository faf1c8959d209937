// Writes the seed corpus of the binary readers into DIR/{references,checkpoint,dynamixel}/: a
// small valid reference file, a valid checkpoint envelope, and Dynamixel status and instruction
// packets. (The config seeds are configs/*.yaml.)  Usage: make_seeds DIR
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "core/data/checkpoint.hpp"
#include "core/data/reference.hpp"
#include "plugins/robots/leap_dynamixel/dynamixel_protocol.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds DIR\n";
    return 2;
  }
  const fs::path dir(argv[1]);
  for (const char* sub : {"references", "checkpoint", "dynamixel"}) fs::create_directories(dir / sub);

  dt::ReferenceSet set;
  set.hand = "dextrack.hand.allegro";
  for (int d = 0; d < 3; ++d) set.dof_names.push_back("j" + std::to_string(d));
  dt::ObjectModel box;
  box.id = "box_a";
  box.category = "box";
  dt::ObjectPart part;
  part.type = 2;  // DT_GEOM_BOX
  part.size = Eigen::Vector3d(0.03, 0.03, 0.03);
  box.parts.push_back(part);
  set.objects[box.id] = box;
  dt::Reference r;
  r.name = "seq";
  r.object_id = "box_a";
  r.split = "S0";
  r.dofs = 3;
  r.hand_qpos.assign(2 * 3, 0.1);
  r.object_pos = {0, 0, 0.03, 0, 0, 0.04};
  r.object_quat = {1, 0, 0, 0, 1, 0, 0, 0};
  set.sequences.push_back(r);
  dt::write_references((dir / "references" / "tiny.h5").string(), set);

  dt::write_checkpoint_bytes((dir / "checkpoint" / "tiny.ckpt").string(),
                             {{"learner", "dextrack.learner.ppo_il"}, {"observation_dim", 4}, {"action_dim", 2}},
                             std::string("learner bytes"));

  namespace dx = dt::dynamixel;
  const auto save = [&](const char* name, const dx::Bytes& bytes) {
    std::ofstream(dir / "dynamixel" / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  };
  save("ping", dx::ping(1));
  save("status", dx::status_packet(3, 0, {0x10, 0x27, 0x00, 0x00}));
  save("status_error", dx::status_packet(7, 0x80, {}));
  save("sync_read", dx::sync_read(126, 10, {0, 1, 2, 3}));
  dx::Bytes two = dx::status_packet(1, 0, {1, 2, 3, 0xFF, 0xFF, 0xFD});  // byte stuffing
  const dx::Bytes next = dx::status_packet(2, 0, {4});
  two.insert(two.end(), next.begin(), next.end());
  save("two_packets", two);
  std::cout << "seeds in " << dir.string() << "\n";
  return 0;
}
