// The readers of outside input refuse what they cannot hold before reserving memory for it, and
// every refusal is one line naming the file (and the line, for text files) and what was
// expected: LAMMPS data files, checkpoints, the two dump formats, the settings; and the seed
// corpus of tests/fuzz, real files of real runs, is read without complaint.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <tuple>

#include "ScratchFiles.hpp"
#include "app/SweepTable.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"
#include "io/SnapshotReader.hpp"
#include "model/Units.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  static const fs::path dir = test::freshPath("chute_limits_", "files");
  fs::create_directories(dir);
  return dir / name;
}

// The message of what call throws, which must come within a second (nothing huge reserved or
// read), be one line, and mention every one of mentions.
void expectRefused(const std::function<void()>& call, std::initializer_list<std::string> mentions) {
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    call();
    ADD_FAILURE() << "accepted; expected a refusal mentioning " << *mentions.begin();
    return;
  } catch (const std::exception& e) {
    message = e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 1.0) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const std::string& m : mentions)
    EXPECT_NE(message.find(m), std::string::npos) << "'" << m << "' not in: " << message;
}

// ---- LAMMPS data files --------------------------------------------------------------------

constexpr const char* kDensity = "1.909859317102744"; // 6/pi: m = 1

// A data file: header lines, then the Atoms lines (and a Velocities section when given).
std::string dataFile(const std::string& header, const std::string& atoms,
                     const std::string& velocities = "") {
  std::string s = "LAMMPS data file\n\n" + header + "\nAtoms # sphere\n\n" + atoms;
  if (!velocities.empty())
    s += "\nVelocities\n\n" + velocities;
  return s;
}

const std::string kHeader3 = "3 atoms\n2 atom types\n0 5 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n";

std::string atom(int id, int type, const std::string& x, const std::string& y,
                 const std::string& z) {
  return std::to_string(id) + " " + std::to_string(type) + " 1 " + kDensity + " " + x + " " + y +
         " " + z + "\n";
}

const std::string kAtoms3 =
    atom(1, 2, "1", "1", "0.5") + atom(2, 1, "2", "2", "2") + atom(3, 1, "3", "3", "3");

// Writes text as name and expects readLammpsData to refuse it naming file:line and mentions.
void expectDataRefused(const std::string& name, const std::string& text, int line,
                       std::initializer_list<std::string> mentions) {
  const fs::path f = scratch(name);
  test::writeText(f, text);
  const std::string where = f.string() + ":" + std::to_string(line) + ":";
  expectRefused([&] { readLammpsData(f.string()); }, {where});
  expectRefused([&] { readLammpsData(f.string()); }, mentions);
}
} // namespace

TEST(ReaderLimits, ADataFileIsReadWithItsVelocitiesAndBox) {
  const fs::path f = scratch("good.data");
  test::writeText(f, dataFile(kHeader3, kAtoms3, "3 0 0 0 0 0 1\n2 1 2 3 4 5 6\n1 9 9 9 9 9 9\n"));
  const LammpsState st = readLammpsData(f.string());
  ASSERT_EQ(st.particles.size(), 3u);
  EXPECT_EQ(st.box.lx, 5.0);
  EXPECT_EQ(st.particles.vz[1], 3.0);
  EXPECT_EQ(st.particles.wz[2], 1.0);
  EXPECT_EQ(st.particles.vx[0], 0.0) << "the bed is frozen whatever the file says";
}

TEST(ReaderLimits, AnAtomCountOfTenToTheTwelveIsRefusedBeforeAnythingIsReserved) {
  expectDataRefused(
      "huge.data",
      dataFile("1000000000000 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 3,
      {"1000000000000 atoms", "expected at most"});
  // Within the 32-bit ids, but more lines than the file can hold.
  expectDataRefused("more.data",
                    dataFile("2000000000 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3),
                    3, {"2000000000 atoms", "holds at most"});
  // A count the file could hold but does not.
  expectDataRefused("short.data",
                    dataFile("5 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 12,
                    {"file ends after 3 of 5 atoms"});
}

TEST(ReaderLimits, DataFileIdsOutOfRangeOrRepeatedAreRefusedWithTheLine) {
  expectDataRefused(
      "zero-id.data",
      dataFile(kHeader3, atom(0, 1, "1", "1", "1") + kAtoms3.substr(kAtoms3.find('\n') + 1)), 11,
      {"atom id 0", "expected 1 to 2147483647"});
  expectDataRefused("big-id.data",
                    dataFile(kHeader3, atom(1, 1, "1", "1", "1") + "2147483648 1 1 " + kDensity +
                                           " 2 2 2\n" + atom(3, 1, "3", "3", "3")),
                    12, {"atom id 2147483648"});
  expectDataRefused("repeated-id.data",
                    dataFile(kHeader3, atom(1, 1, "1", "1", "1") + atom(2, 1, "2", "2", "2") +
                                           atom(1, 1, "3", "3", "3")),
                    13, {"atom id 1 is repeated"});
  expectDataRefused("velocity-id.data",
                    dataFile(kHeader3, kAtoms3, "1 0 0 0 0 0 0\n7 0 0 0 0 0 0\n"), 18,
                    {"Velocities names atom 7"});
  expectDataRefused("velocity-twice.data",
                    dataFile(kHeader3, kAtoms3, "1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n1 0 0 0 0 0 0\n"),
                    19, {"atom 1 has a second velocity", "line 17"});
}

TEST(ReaderLimits, DataFileUnknownTypesAndSwappedBoundsAreRefusedWithTheLine) {
  expectDataRefused(
      "type.data",
      dataFile(kHeader3, kAtoms3.substr(0, kAtoms3.rfind('\n', kAtoms3.size() - 2) + 1) +
                             atom(3, 3, "3", "3", "3")),
      13, {"atom 3 has type 3", "expected 1 (mobile) or 2 (frozen bed)"});
  expectDataRefused("swapped-x.data",
                    dataFile("3 atoms\n5 0 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 4,
                    {"xlo < xhi"});
  expectDataRefused("equal-y.data",
                    dataFile("3 atoms\n0 5 xlo xhi\n2 2 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 5,
                    {"ylo < yhi"});
  expectDataRefused("swapped-z.data",
                    dataFile("3 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n6 0 zlo zhi\n", kAtoms3), 6,
                    {"zlo < zhi"});
  expectDataRefused("wide.data",
                    dataFile("3 atoms\n0 1e7 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 4,
                    {"expected at most 2097152 d"});
}

TEST(ReaderLimits, DataFileNonFiniteNumbersAreRefusedWithTheLine) {
  expectDataRefused("nan-x.data",
                    dataFile(kHeader3, atom(1, 1, "nan", "1", "1") + atom(2, 1, "2", "2", "2") +
                                           atom(3, 1, "3", "3", "3")),
                    11, {"expected 'id type diameter density x y z'"});
  expectDataRefused("inf-box.data",
                    dataFile("3 atoms\n-inf inf xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3), 4,
                    {"finite"});
  expectDataRefused("huge-box.data",
                    dataFile("3 atoms\n-1e999 1e999 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n", kAtoms3),
                    4, {"finite"});
  expectDataRefused("nan-diameter.data",
                    dataFile(kHeader3, "1 1 nan " + std::string(kDensity) + " 1 1 1\n" +
                                           atom(2, 1, "2", "2", "2") + atom(3, 1, "3", "3", "3")),
                    11, {"expected 'id type diameter density x y z'"});
  expectDataRefused("inf-velocity.data", dataFile(kHeader3, kAtoms3, "2 0 1e999 0 0 0 0\n"), 17,
                    {"expected 'id vx vy vz wx wy wz'"});
}

TEST(ReaderLimits, DataFileMobileSpheresOutsideTheBoxInZAreRefusedWithTheLine) {
  expectDataRefused("below.data",
                    dataFile(kHeader3, atom(1, 2, "1", "1", "0.5") + atom(2, 1, "2", "2", "-0.1") +
                                           atom(3, 1, "3", "3", "3")),
                    12, {"mobile atom 2 has z = -0.1", "zlo 0 <= z <= zhi 6"});
  expectDataRefused("above.data",
                    dataFile(kHeader3, atom(1, 2, "1", "1", "0.5") + atom(2, 1, "2", "2", "2") +
                                           atom(3, 1, "3", "3", "6.5")),
                    13, {"mobile atom 3 has z = 6.5"});
  expectDataRefused("no-z.data", dataFile("3 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n", kAtoms3), 7,
                    {"zlo zhi"});
}

TEST(ReaderLimits, DataFilePeriodicCoordinatesOutsideTheBoxAreWrapped) {
  const fs::path f = scratch("wrapped.data");
  // x from -1 to 4 (lx = 5), y from 0 to 5: LAMMPS remaps such atoms into the box.
  test::writeText(f, dataFile("3 atoms\n-1 4 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n",
                              atom(1, 2, "-1.5", "5.5", "0.5") + atom(2, 1, "11", "-12", "2") +
                                  atom(3, 1, "0", "2.5", "3")));
  const LammpsState st = readLammpsData(f.string());
  const auto& p = st.particles;
  EXPECT_DOUBLE_EQ(p.x[0], 4.5);
  EXPECT_DOUBLE_EQ(p.y[0], 0.5);
  EXPECT_DOUBLE_EQ(p.x[1], 2.0);
  EXPECT_DOUBLE_EQ(p.y[1], 3.0);
  EXPECT_DOUBLE_EQ(p.x[2], 1.0) << "positions are kept relative to xlo";
  // More than LAMMPS's 512 images away: refused.
  expectDataRefused("far.data",
                    dataFile(kHeader3, atom(1, 2, "1", "1", "0.5") + atom(2, 1, "1e9", "2", "2") +
                                           atom(3, 1, "3", "3", "3")),
                    12, {"atom 2 has x = ", "512 periodic box lengths"});
}

TEST(ReaderLimits, DataFileSectionsInAnotherAtomStyleOrTwiceAreRefused) {
  const std::string atomic = "LAMMPS data file\n\n1 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n"
                             "\nAtoms # atomic\n\n1 1 1 1 1\n";
  expectDataRefused("atomic.data", atomic, 8, {"atom_style sphere"});
  expectDataRefused("twice.data", dataFile(kHeader3, kAtoms3) + "\nAtoms # sphere\n\n" + kAtoms3,
                    15, {"a second Atoms section"});
}

// ---- checkpoints ----------------------------------------------------------------------------

namespace {
SimulationState twoSpheres() {
  SimulationState s;
  s.particles.add(1, ParticleType::Bed, 1, 1, 0.5);
  s.particles.add(2, ParticleType::Mobile, 1.2, 1, 1.4);
  s.x0 = s.particles.x;
  s.y0 = s.particles.y;
  s.z0 = s.particles.z;
  s.list.i = {0};
  s.list.j = {1};
  s.history.resize(1);
  return s;
}

std::string bytesOf(const fs::path& f) {
  return test::slurp(f);
}

// The checkpoint file with payload bytes [at, at + 8) set to v, its checksum made right again.
std::string patched(std::string file, std::size_t payloadAt, std::uint64_t v) {
  std::memcpy(file.data() + 16 + payloadAt, &v, sizeof v);
  std::uint64_t n = 0;
  std::memcpy(&n, file.data() + 8, sizeof n);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = 16; k < 16 + n; ++k)
    h = (h ^ static_cast<unsigned char>(file[k])) * 1099511628211ULL;
  std::memcpy(file.data() + 16 + n, &h, sizeof h);
  return file;
}

void expectCheckpointRefused(const std::string& name, const SimulationState& s,
                             std::initializer_list<std::string> mentions) {
  const fs::path f = scratch(name);
  Checkpoint c;
  c.state = s;
  writeCheckpoint(f.string(), c);
  expectRefused([&] { readCheckpoint(f.string()); }, {f.string(), "corrupt checkpoint"});
  expectRefused([&] { readCheckpoint(f.string()); }, mentions);
}

// Payload offsets with empty texts: config, protocol state (8 each), three output offsets,
// step, rebuilds, tilt, damping (8 each), then the particle count and the first column.
constexpr std::size_t kParticleCountAt = 8 + 8 + 3 * 8 + 4 * 8;
constexpr std::size_t kFirstColumnAt = kParticleCountAt + 8;
} // namespace

TEST(ReaderLimits, ACheckpointIsReadBack) {
  const fs::path f = scratch("good.chk");
  Checkpoint c;
  c.state = twoSpheres();
  writeCheckpoint(f.string(), c);
  const Checkpoint back = readCheckpoint(f.string());
  EXPECT_EQ(back.state.particles.size(), 2u);
  EXPECT_EQ(back.state.list.j[0], 1u);
}

TEST(ReaderLimits, ACheckpointCountOrColumnPastTheEndIsRefusedBeforeAnythingIsReserved) {
  const fs::path good = scratch("counts.chk");
  Checkpoint c;
  c.state = twoSpheres();
  writeCheckpoint(good.string(), c);
  const std::string file = bytesOf(good);
  std::uint64_t two = 0;
  std::memcpy(&two, file.data() + 16 + kParticleCountAt, 8);
  ASSERT_EQ(two, 2u) << "the particle count where the test expects it";
  const fs::path count = scratch("count.chk"), column = scratch("column.chk");
  test::writeText(count, patched(file, kParticleCountAt, 1000000000000ULL));
  expectRefused([&] { readCheckpoint(count.string()); },
                {count.string(), "1000000000000 particles", "expected at most"});
  test::writeText(column, patched(file, kFirstColumnAt, 1000000000000ULL));
  expectRefused([&] { readCheckpoint(column.string()); },
                {column.string(), "1000000000000 entries", "expected 2"});
}

TEST(ReaderLimits, ACheckpointWithBadIdsTypesNumbersOrPairsIsRefused) {
  SimulationState s = twoSpheres();
  s.particles.id[1] = 1;
  expectCheckpointRefused("repeated-id.chk", s, {"atom id 1 is repeated"});
  s = twoSpheres();
  s.particles.id[0] = 0;
  expectCheckpointRefused("zero-id.chk", s, {"slot 0 has id 0"});
  s = twoSpheres();
  s.particles.type[1] = static_cast<ParticleType>(3);
  expectCheckpointRefused("type.chk", s, {"slot 1 has type 3"});
  s = twoSpheres();
  s.particles.invMass[0] = 1.0;
  expectCheckpointRefused("mass.chk", s, {"slot 0 of type 2 has inverse mass 1, expected 0"});
  s = twoSpheres();
  s.particles.z[1] = std::nan("");
  expectCheckpointRefused("nan.chk", s, {"slot 1 has z = nan"});
  s = twoSpheres();
  s.particles.vx[1] = INFINITY;
  expectCheckpointRefused("inf.chk", s, {"slot 1 has vx = inf"});
  s = twoSpheres();
  s.list.i[0] = 1;
  s.list.j[0] = 0;
  expectCheckpointRefused("pair-order.chk", s, {"pair 0 joins slots 1 and 0, expected i < j < 2"});
  s = twoSpheres();
  s.list.j[0] = 5;
  expectCheckpointRefused("pair-slot.chk", s, {"pair 0 joins slots 0 and 5"});
  s = twoSpheres();
  s.list.i = {0, 0};
  s.list.j = {1, 1};
  s.history.resize(2);
  expectCheckpointRefused("pair-twice.chk", s, {"the pair of slots 0 and 1 is repeated"});
  s = twoSpheres();
  s.history.touching[0] = 0.5;
  expectCheckpointRefused("flag.chk", s, {"pair 0 has flags touching = 0.5"});
  s = twoSpheres();
  s.thetaDeg = 91;
  expectCheckpointRefused("tilt.chk", s, {"tilt 91 degrees"});
}

// ---- dumps --------------------------------------------------------------------------------

namespace {
std::string frameHeader(long long step, const std::string& countItem, long long count,
                        const std::string& bounds = "0 5\n0 5\n0 6\n") {
  return "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: " + countItem + "\n" +
         std::to_string(count) + "\nITEM: BOX BOUNDS pp pp fm\n" + bounds;
}

std::string particleFrame(long long step, const std::string& atoms, long long count = -1,
                          const std::string& bounds = "0 5\n0 5\n0 6\n") {
  if (count < 0)
    count = static_cast<long long>(std::count(atoms.begin(), atoms.end(), '\n'));
  return frameHeader(step, "NUMBER OF ATOMS", count, bounds) +
         "ITEM: ATOMS id type x y z vx vy vz wx wy wz radius\n" + atoms;
}

std::string dumpAtom(int id, int type, const std::string& x, const std::string& z) {
  return std::to_string(id) + " " + std::to_string(type) + " " + x + " 1 " + z +
         " 0 0 0 0 0 0 0.5\n";
}

const std::string kDumpAtoms =
    dumpAtom(1, 2, "1", "0.5") + dumpAtom(2, 1, "1.9", "1") + dumpAtom(3, 1, "3", "3");

std::string contactFrame(long long step, const std::string& rows, long long count = -1) {
  if (count < 0)
    count = static_cast<long long>(std::count(rows.begin(), rows.end(), '\n'));
  return frameHeader(step, "NUMBER OF ENTRIES", count) +
         "ITEM: ENTRIES id1 id2 bx by bz fnx fny fnz ftx fty ftz fn ft overlap plastic\n" + rows;
}

std::string contact(int a, int b) {
  return std::to_string(a) + " " + std::to_string(b) + " -0.9 0 -0.5 1 0 1 0 0 0 1 0 0.01 0\n";
}

// Reads every snapshot of the two dumps.
void readAll(const fs::path& particles, const fs::path& contacts) {
  SnapshotReader r(particles.string(), contacts.string(), SnapshotMeta{});
  Snapshot s;
  while (r.next(s)) {
  }
}

// Writes the two dumps and expects them refused naming whichFile:line and mentions.
void expectDumpsRefused(const std::string& name, const std::string& particles,
                        const std::string& contacts, bool inContacts, int line,
                        std::initializer_list<std::string> mentions) {
  const fs::path p = scratch(name + ".lammpstrj"), c = scratch(name + ".contacts");
  test::writeText(p, particles);
  test::writeText(c, contacts);
  const std::string where = (inContacts ? c : p).string() + ":" + std::to_string(line) + ":";
  expectRefused([&] { readAll(p, c); }, {where});
  expectRefused([&] { readAll(p, c); }, mentions);
}
} // namespace

TEST(ReaderLimits, DumpsAreReadAndWrappedIntoTheBox) {
  const fs::path p = scratch("good.lammpstrj"), c = scratch("good.contacts");
  test::writeText(p,
                  particleFrame(10, kDumpAtoms) +
                      particleFrame(20, dumpAtom(1, 2, "1", "0.5") + dumpAtom(2, 1, "-0.5", "1") +
                                            dumpAtom(3, 1, "12", "3")));
  test::writeText(c, contactFrame(20, contact(1, 2)));
  SnapshotReader r(p.string(), c.string(), SnapshotMeta{});
  Snapshot s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.step, 20);
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_DOUBLE_EQ(s.x[1], 4.5);
  EXPECT_DOUBLE_EQ(s.x[2], 2.0);
  EXPECT_FALSE(r.next(s));
}

TEST(ReaderLimits, DumpCountsOfTenToTheTwelveAreRefusedBeforeAnythingIsReserved) {
  const std::string particles = particleFrame(10, kDumpAtoms);
  expectDumpsRefused("huge-contacts", particles, contactFrame(10, contact(1, 2), 1000000000000LL),
                     true, 4, {"count 1000000000000", "expected at most"});
  expectDumpsRefused("many-contacts", particles, contactFrame(10, contact(1, 2), 100000), true, 4,
                     {"count 100000", "hold at most"});
  expectDumpsRefused("huge-atoms", particleFrame(10, kDumpAtoms, 1000000000000LL),
                     contactFrame(10, contact(1, 2)), false, 4, {"count 1000000000000"});
}

TEST(ReaderLimits, DumpIdsRepeatedOrOutOfRangeAndUnknownTypesAreRefusedWithTheLine) {
  const std::string contacts = contactFrame(10, contact(1, 2));
  expectDumpsRefused("repeated-atom",
                     particleFrame(10, dumpAtom(2, 1, "1", "1") + dumpAtom(1, 2, "1", "0.5") +
                                           dumpAtom(2, 1, "3", "3")),
                     contacts, false, 12, {"atom id 2 is repeated (first on line 10)"});
  expectDumpsRefused("zero-atom", particleFrame(10, dumpAtom(0, 1, "1", "1") + kDumpAtoms),
                     contacts, false, 10, {"atom id 0"});
  expectDumpsRefused("type", particleFrame(10, kDumpAtoms + dumpAtom(4, 3, "1", "1")), contacts,
                     false, 13, {"type 1 or 2"});
  expectDumpsRefused("repeated-contact", particleFrame(10, kDumpAtoms),
                     contactFrame(10, contact(1, 2) + contact(2, 3) + contact(1, 2)), true, 12,
                     {"the contact of atoms 1 and 2 is repeated (first on line 10)"});
  expectDumpsRefused("missing-atom", particleFrame(10, kDumpAtoms), contactFrame(10, contact(2, 7)),
                     true, 10, {"contact names atom 7"});
}

TEST(ReaderLimits, DumpSwappedBoundsNonFiniteNumbersAndSpheresOutsideInZAreRefusedWithTheLine) {
  const std::string contacts = contactFrame(10, contact(1, 2));
  expectDumpsRefused("swapped", particleFrame(10, kDumpAtoms, -1, "0 5\n5 0\n0 6\n"), contacts,
                     false, 7, {"hi > lo"});
  expectDumpsRefused("nan",
                     particleFrame(10, dumpAtom(1, 2, "1", "0.5") + dumpAtom(2, 1, "nan", "1") +
                                           dumpAtom(3, 1, "3", "3")),
                     contacts, false, 11, {"finite numbers"});
  expectDumpsRefused("inf-contact", particleFrame(10, kDumpAtoms),
                     contactFrame(10, "1 2 inf 0 -0.5 1 0 1 0 0 0 1 0 0.01 0\n"), true, 10,
                     {"finite numbers"});
  expectDumpsRefused("below",
                     particleFrame(10, dumpAtom(1, 2, "1", "0.5") + dumpAtom(2, 1, "2", "-1") +
                                           dumpAtom(3, 1, "3", "3")),
                     contacts, false, 11, {"mobile atom 2 has z = -1", "zlo 0 <= z <= zhi 6"});
  expectDumpsRefused("above", particleFrame(10, kDumpAtoms + dumpAtom(4, 1, "2", "7")), contacts,
                     false, 13, {"mobile atom 4 has z = 7"});
  expectDumpsRefused("far", particleFrame(10, kDumpAtoms + dumpAtom(4, 1, "1e9", "2")), contacts,
                     false, 13, {"512 periodic box lengths"});
}

// ---- settings -----------------------------------------------------------------------------

TEST(ReaderLimits, SettingsRefuseABoxTheCellListCannotHold) {
  Settings s;
  expectRefused([&] { s.setAssignment("lx=1e300"); }, {"--set", "'lx'", "2097152"});
  const fs::path f = scratch("wide.toml");
  test::writeText(f, "ly = 3e6\n");
  expectRefused([&] { Settings().loadToml(f.string()); }, {f.string(), "'ly'"});
  expectRefused([&] { s.setAssignment("init=a\tb"); }, {"'init'", "UTF-8 text without control"});
  expectRefused([&] { s.setAssignment(std::string("init=a\xff")); }, {"'init'"});
}

// Values the settings accept are written into config.toml so that it reads back the same:
// numbers that from_chars takes but TOML does not ("22.", ".5", "007"), quotes and backslashes.
TEST(ReaderLimits, TheWrittenConfigurationReadsBackTheSame) {
  Settings s;
  for (const char* kv : {"theta=22.", "mu=.5", "n=0012", "seed=7e0", "init=/tmp/a\"b\\c d.data",
                         "sweep_angles=25,24.5"})
    s.setAssignment(kv);
  RunConfig::from(s);
  Settings back;
  back.loadTomlText(s.toToml(), "config.toml");
  EXPECT_EQ(back.real("theta"), 22.0);
  EXPECT_EQ(back.real("mu"), 0.5);
  EXPECT_EQ(back.integer("n"), 12);
  EXPECT_EQ(back.integer("seed"), 7);
  EXPECT_EQ(back.text("init"), "/tmp/a\"b\\c d.data");
  EXPECT_EQ(back.text("sweep_angles"), "25,24.5");
  Settings again; // and writing it again changes nothing
  again.loadTomlText(back.toToml(), "config.toml");
  EXPECT_EQ(again.toToml(), back.toToml());
}

// Non-ASCII characters are TOML only in strings and comments; elsewhere they are refused before
// toml++ 3.3 parses them (some of them make it reach __builtin_unreachable()).
TEST(ReaderLimits, SettingsRefuseNonAsciiCharactersOutsideStringsAndComments) {
  const fs::path ok = scratch("accents.toml");
  test::writeText(ok, "# 22\u00b0, caf\u00e9\ninit = \"/tmp/caf\u00e9.data\"  # \u00e9\n"
                      "sweep_angles = '25,24'\n");
  Settings s;
  s.loadToml(ok.string());
  EXPECT_EQ(s.text("init"), "/tmp/caf\u00e9.data");
  // Wherever TOML lets a string begin, its non-ASCII characters pass the check, and toml++
  // parses the document: chute then refuses it for its keys (not chute's) or its tables and
  // arrays (not settings), which shows that the document itself was read.
  for (const char* text :
       {"\"caf\u00e9\" = 1\n", "a.\"\u00e9\" = 1\n", "a . \"\u00e9\" = 1\n", "[\"\u00e9\"]\n",
        "[[ \"\u00e9\" ]]\n", "a = [\"\u00e9\", '\u00e9']\n",
        "a = [ # a comment\n  \"\u00e9\",\n]\n", "init = \"caf\u00e9\"\r\na = '\u00e9'\r\n",
        "a = \"\"\"x\"\"\"\nb = \"\u00e9\"\n"}) {
    const fs::path f = scratch("string-places.toml");
    test::writeText(f, text);
    try {
      Settings().loadToml(f.string());
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_TRUE(what.find("unknown setting") != std::string::npos ||
                  what.find("must be a number, a string or true/false") != std::string::npos)
          << text << what;
    }
  }
  for (const auto& [name, text, line] :
       {std::tuple<std::string, std::string, int>{"after-value.toml", "n = 5\u00e9\n", 1},
        {"key.toml", "n = 5\n\u00e9 = 1\n", 2},
        {"multi-line.toml", "init = \"\"\"a\\\n  \u00e9\"\"\"\n", 2},
        // a quote inside a bare value opens no string (the fuzzer's input, shortened), nor one
        // after '.', '[', '{' or '=' inside it
        {"quote-in-value.toml", "n = 5\ninit=+stead'tt\u0120b\n", 2},
        {"after-dot.toml", "n = 1.'\u0120'\n", 1},
        {"after-bracket.toml", "n = 5['\u0120'\n", 1},
        {"after-brace.toml", "n = +{\"\u0120\"\n", 1},
        {"after-equals.toml", "n = 5='\u0120'\n", 1},
        {"in-array.toml", "a = [1, 2.'\u0120']\n", 1},
        {"after-date.toml", "a = 1979-05-27 0.'\u0120'\n", 1},
        // from an inline table on, anywhere (its keys and values are not told apart)
        {"table-then-comment.toml", "x = {a=\"#\"}\u00e9\n", 1},
        {"table-comma.toml", "x = {a=\",\", b=1\u00e9}\n", 1},
        {"table-in-array.toml", "a = [{b=[1]},\n  1.'\u00e9']\n", 2},
        {"table-string.toml", "a = { b = \"\u00e9\" }\n", 1}}) {
    const fs::path f = scratch(name);
    test::writeText(f, text);
    expectRefused([&] { Settings().loadToml(f.string()); },
                  {f.string() + ":" + std::to_string(line) + ":", "non-ASCII"});
  }
  // A byte-order mark is no character of the document, as for toml++.
  const fs::path bom = scratch("bom.toml");
  test::writeText(bom, "\xEF\xBB\xBFn = 5\n");
  Settings withBom;
  withBom.loadToml(bom.string());
  EXPECT_EQ(withBom.integer("n"), 5);
  // The position named is the character's own (line 2, column 15).
  const fs::path f = scratch("quote-in-value.toml");
  expectRefused([&] { Settings().loadToml(f.string()); }, {f.string() + ":2:15:", "non-ASCII"});
}

// ---- row files ------------------------------------------------------------------------------

TEST(ReaderLimits, ARowFileCountPastAnIntIsRefusedNamingTheFile) {
  const fs::path good = fs::path(CHUTE_SOURCE_DIR) / "tests/fuzz/corpus/row_file/flowing.json";
  const std::string text = test::slurp(good);
  ASSERT_NE(text.find("\"configurations\": 2,"), std::string::npos);
  for (const char* bad : {"2e300", "-1", "2147483648", "2.5"}) {
    std::string t = text;
    t.replace(t.find("\"configurations\": 2,"), 20,
              std::string("\"configurations\": ") + bad + ",");
    const fs::path f = scratch(std::string("row-") + bad + ".json");
    test::writeText(f, t);
    expectRefused([&] { readRowFile(f.string()); }, {f.string(), "'configurations'"});
  }
}

// ---- the seed corpus --------------------------------------------------------------------

// The fuzz seeds are real files of real runs (tests/fuzz/corpus): each is read without error,
// so that the limits above refuse nothing chute itself writes.
TEST(ReaderLimits, TheRealFilesOfTheFuzzCorpusAreAccepted) {
  const fs::path corpus = fs::path(CHUTE_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
  int files = 0;
  for (const auto& e : fs::directory_iterator(corpus / "lammps_data")) {
    EXPECT_NO_THROW(readLammpsData(e.path().string())) << e.path();
    ++files;
  }
  for (const auto& e : fs::directory_iterator(corpus / "checkpoint")) {
    EXPECT_NO_THROW(settingsFromToml(readCheckpoint(e.path().string()).configToml, "chk"))
        << e.path();
    ++files;
  }
  for (const auto& e : fs::directory_iterator(corpus / "row_file")) {
    EXPECT_NO_THROW(readRowFile(e.path().string())) << e.path();
    ++files;
  }
  for (const auto& e : fs::directory_iterator(corpus / "settings")) {
    // The TOML part; the --set lines after "%%set" are the fuzz target's own format.
    std::string text = test::slurp(e.path());
    text = text.substr(0, text.find("\n%%set\n"));
    EXPECT_NO_THROW(settingsFromToml(text, e.path().string())) << e.path();
    ++files;
  }
  for (const auto& e : fs::directory_iterator(corpus / "snapshot")) {
    const std::string text = test::slurp(e.path());
    const std::size_t marker = text.find("%%contacts\n");
    ASSERT_NE(marker, std::string::npos) << e.path();
    const fs::path p = scratch("seed.lammpstrj"), c = scratch("seed.contacts");
    test::writeText(p, text.substr(0, marker));
    test::writeText(c, text.substr(marker + 11));
    EXPECT_NO_THROW(readAll(p, c)) << e.path();
    ++files;
  }
  EXPECT_GE(files, 10);
}
