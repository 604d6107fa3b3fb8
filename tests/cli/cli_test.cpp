// The navspace tool end to end: the built-in world, files written by demo-data read back in each
// format, eval, and bad input (exit status 2, a message naming the problem, no output written).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "navspace/output/map_files.h"
#include "test_util.h"

namespace navspace {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = 0;
  std::string output;  // stdout and stderr
};

// `before` is a shell prefix, such as "cat FILE | " to give the tool a pipe.
CliRun Navspace(const std::string& args, const std::string& before = "") {
  const std::string cmd = before + std::string(NAVSPACE_CLI) + " " + args + " 2>&1";
  CliRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    run.status = -1;
    return run;
  }
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) run.output.append(buf.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return run;
}

// The end of a long output (LD_DEBUG's), where a failure says what went wrong.
std::string Tail(const std::string& s, size_t n = 3000) {
  return s.size() <= n ? s : "[...]" + s.substr(s.size() - n);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The program answers --help, --version and a bad command line without loading the libraries
// (PCL, OMPL, FCL, VTK and navspace's own): only the commands library, loaded to run a
// subcommand, links them.
TEST(Cli, HelpAndBadCommandLinesLoadNoLibraries) {
  for (const char* args :
       {"--help", "--version", "build --help", "plan --help", "build --no-such-option"}) {
    const CliRun run = Navspace(args, "LD_DEBUG=files ");
    EXPECT_EQ(run.status, std::string(args).find("no-such") == std::string::npos ? 0 : 2)
        << args << "\n"
        << Tail(run.output);
    for (const char* lib :
         {"libpcl_", "libompl", "libfcl", "libvtk", "libnavspace", "navspace_commands"}) {
      EXPECT_EQ(run.output.find(lib), std::string::npos) << args << " loads " << lib << "\n"
                                                         << Tail(run.output);
    }
  }
  const CliRun version = Navspace("--version");
  EXPECT_NE(version.output.find("0."), std::string::npos) << version.output;
  // A subcommand does load them: build, eval and demo-data the core module, which links
  // navspace's core library and no VTK, OMPL, FCL or Ipopt; plan and export the planning module;
  // build --dense and regulate the whole one.
  const std::string built = test::ScratchDir("loads_build");
  for (const std::string& args : {"demo-data --out " + test::ScratchDir("loads"),
                                  "build --out " + built, "eval --map " + built}) {
    const CliRun run = Navspace(args, "LD_DEBUG=files ");
    ASSERT_EQ(run.status, 0) << args << "\n" << Tail(run.output);
    EXPECT_NE(run.output.find("navspace_core_commands.so"), std::string::npos) << args;
    EXPECT_NE(run.output.find("libnavspace.so"), std::string::npos) << args;
    for (const char* lib : {"libvtk", "libompl", "libfcl", "libipopt", "navspace_commands.so"}) {
      EXPECT_EQ(run.output.find(lib), std::string::npos) << args << " loads " << lib;
    }
  }
  const nlohmann::json report = nlohmann::json::parse(Slurp(built + "/report.json"));
  const nlohmann::json& process = report.at("process_s");
  double stages = 0.0;
  for (const char* stage : {"start", "read", "build", "write"}) {
    EXPECT_GT(process.at(stage).get<double>(), 0.0) << stage;
    stages += process.at(stage).get<double>();
  }
  EXPECT_NEAR(process.at("total").get<double>(), stages, 1e-3);
  EXPECT_GE(process.at("build").get<double>(), report.at("timings_s").at("total").get<double>());
  const std::string export_args =
      "export --map " + built + " --format obj --out " + test::ScratchDir("loads_export");
#ifdef NAVSPACE_WITH_PLAN
  // plan and export: the planning module, with OMPL and FCL and without PCL's surface methods
  // (and their VTK).
  for (const std::string& args :
       {export_args, "plan --map " + built + " --out " + test::ScratchDir("loads_plan")}) {
    const CliRun run = Navspace(args, "LD_DEBUG=files ");
    ASSERT_EQ(run.status, 0) << args << "\n" << Tail(run.output);
    EXPECT_NE(run.output.find("navspace_plan_commands.so"), std::string::npos) << args;
    EXPECT_NE(run.output.find("libfcl"), std::string::npos) << args;
    for (const char* lib :
         {"libvtk", "libpcl_surface", "navspace_commands.so", "navspace_core_commands.so"}) {
      EXPECT_EQ(run.output.find(lib), std::string::npos) << args << " loads " << lib;
    }
  }
#else
  const CliRun run = Navspace(export_args, "LD_DEBUG=files ");
  ASSERT_EQ(run.status, 0) << Tail(run.output);
  EXPECT_NE(run.output.find("navspace_commands.so"), std::string::npos);
#endif
  // build --dense: the whole one.
  const CliRun all =
      Navspace("build --dense --out " + test::ScratchDir("loads_dense"), "LD_DEBUG=files ");
  ASSERT_EQ(all.status, 0) << Tail(all.output);
  EXPECT_NE(all.output.find("navspace_commands.so"), std::string::npos);
  EXPECT_EQ(all.output.find("navspace_core_commands.so"), std::string::npos);
}

// The program puts its heap on huge pages (main.cpp) where the kernel offers them, and says how
// much in report.json; that changes speed only: the same map with and without it
// (NAVSPACE_NO_HUGE_HEAP).
TEST(Cli, HugePageHeapChangesNothingButSpeed) {
  struct Built {
    std::string regions;  // regions.json without the times
    long long advised = -1;
  };
  auto build = [](const std::string& before) {
    const std::string out = test::ScratchDir("huge_heap");
    const CliRun run = Navspace("build --out " + out, before);
    EXPECT_EQ(run.status, 0) << Tail(run.output);
    Built b;
    std::istringstream in(Slurp(out + "/regions.json"));
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("\"time_s\"") == std::string::npos) b.regions += line + "\n";
    }
    b.advised = nlohmann::json::parse(Slurp(out + "/report.json"))
                    .at("huge_page_heap_bytes")
                    .get<long long>();
    return b;
  };
  const Built with = build("env -u NAVSPACE_NO_HUGE_HEAP ");
  const Built without = build("NAVSPACE_NO_HUGE_HEAP=1 ");
  EXPECT_GT(with.regions.size(), 100000u);
  EXPECT_EQ(with.regions, without.regions);
  EXPECT_EQ(without.advised, 0);
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string text;
  const bool offered = std::getline(mode, text) && text.find("[never]") == std::string::npos;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  const bool glibc_heap = false;  // the sanitizer's allocator: nothing is advised
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
  const bool glibc_heap = false;
#else
  const bool glibc_heap = true;
#endif
#else
  const bool glibc_heap = true;
#endif
  if (offered && glibc_heap) {
    EXPECT_GE(with.advised, 256LL << 20) << text;
  } else {
    EXPECT_EQ(with.advised, 0) << text;
  }
}

// One name per concept: build's radius of the body that drove the path is --swept-radius; the
// old --robot-radius (plan's planning robot) is refused with the new name.
TEST(Cli, BuildTakesTheSweptRadiusAndRefusesTheOldName) {
  const CliRun old = Navspace("build --robot-radius 0.1 --out " + test::ScratchDir("old_radius"));
  EXPECT_EQ(old.status, 2) << old.output;
  EXPECT_NE(old.output.find("--swept-radius"), std::string::npos) << old.output;
  const std::string out = test::ScratchDir("swept_radius");
  const CliRun run = Navspace("build --swept-radius 0.1 --out " + out);
  ASSERT_EQ(run.status, 0) << run.output;
  const nlohmann::json report = nlohmann::json::parse(Slurp(out + "/report.json"));
  EXPECT_EQ(report["options"]["filters"]["swept_radius"].get<double>(), 0.1);
  EXPECT_EQ(report["resolved"]["observed_free"]["swept_radius"].get<double>(), 0.1);
}

TEST(Cli, BuildAndEvalOnBuiltInWorld) {
  const std::string out = test::ScratchDir("builtin");
  const CliRun build = Navspace("build --out " + out);
  ASSERT_EQ(build.status, 0) << build.output;
  EXPECT_NE(build.output.find("0 violations"), std::string::npos) << build.output;
  for (const char* f : {"regions.json", "obstacles.ply", "hulls.ply", "top_view.svg", "report.json",
                        "truth.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  const FreeSpaceMap map = ReadRegionsFile(out + "/regions.json");
  EXPECT_GT(map.regions.size(), 20u);
  EXPECT_NE(Slurp(out + "/report.json").find("\"all_certified\": true"), std::string::npos);
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  const CliRun eval = Navspace("eval --map " + out + " --samples 20000");
  ASSERT_EQ(eval.status, 0) << eval.output;
  EXPECT_NE(eval.output.find("coverage"), std::string::npos) << eval.output;
  EXPECT_TRUE(fs::exists(fs::path(out) / "eval.json"));
  // Allowed one core (where taskset is there): more threads asked run on it, said so, and TBB
  // prints no warning of its own.
  if (std::system("command -v taskset > /dev/null 2>&1") == 0) {
    const CliRun one = Navspace("build --threads 4 --out " + out + "_one", "taskset -c 0 ");
    ASSERT_EQ(one.status, 0) << one.output;
    EXPECT_NE(one.output.find("on 1 thread (4 asked, 1 core)"), std::string::npos) << one.output;
    EXPECT_EQ(one.output.find("TBB Warning"), std::string::npos) << one.output;
    EXPECT_EQ(ReadRegionsFile(out + "_one/regions.json").regions.size(), map.regions.size());
  }
}

// Both policies side by side: under `occupied` far less region volume lies outside the true
// free space, and report.json says which policy and how much was seen free.
TEST(Cli, EvalComparesBothUnknownPolicies) {
  const std::string free_dir = test::ScratchDir("policy_free");
  const std::string occ_dir = test::ScratchDir("policy_occupied");
  ASSERT_EQ(Navspace("build --unknown free --out " + free_dir).status, 0);
  const CliRun occ = Navspace("build --out " + occ_dir);  // occupied is the default
  ASSERT_EQ(occ.status, 0) << occ.output;
  EXPECT_NE(occ.output.find("unknown space occupied"), std::string::npos) << occ.output;
  const std::string report = Slurp(occ_dir + "/report.json");
  EXPECT_NE(report.find("\"unknown\": \"occupied\""), std::string::npos);
  EXPECT_NE(report.find("\"free_area\""), std::string::npos);
  const CliRun eval = Navspace("eval --samples 50000 --map " + free_dir + " --map " + occ_dir);
  ASSERT_EQ(eval.status, 0) << eval.output;
  EXPECT_NE(eval.output.find("unknown=occupied"), std::string::npos) << eval.output;
  // Parse the unsafe-share row of the side-by-side table.
  const size_t at = eval.output.find("unsafe share", eval.output.find("side by side"));
  ASSERT_NE(at, std::string::npos) << eval.output;
  std::istringstream row(eval.output.substr(at + std::string("unsafe share").size()));
  double unsafe_free = 0, unsafe_occupied = 0;
  row >> unsafe_free >> unsafe_occupied;
  EXPECT_GT(unsafe_free, 0.1);
  EXPECT_LT(unsafe_occupied, 0.05);
  EXPECT_EQ(Navspace("build --unknown sometimes --out " + free_dir + "/x").status, 2);
}

// demo-data writes the world in several formats; each one builds to the same number of regions.
TEST(Cli, DemoDataFilesBuildInEveryFormat) {
  const std::string data = test::ScratchDir("demo_data");
  const CliRun demo = Navspace("demo-data --out " + data);
  ASSERT_EQ(demo.status, 0) << demo.output;
  // The readers are under test here, not the carving: with `--unknown free` the regions depend
  // on the points alone, so files with and without observations must agree.
  const std::string ref = test::ScratchDir("ref");
  ASSERT_EQ(Navspace("build --unknown free --out " + ref).status, 0);
  const size_t ref_regions = ReadRegionsFile(ref + "/regions.json").regions.size();
  const std::array<std::string, 6> inputs = {
      "--points " + data + "/points.ply --trajectory " + data + "/trajectory_tum.txt",
      "--points " + data + "/points.pcd --trajectory " + data + "/trajectory_tum.txt",
      "--points " + data + "/points.xyz --trajectory " + data + "/trajectory_kitti.txt",
      "--points " + data + "/MapPointsInKeyFrames.txt --trajectory " + data + "/trajectory_tum.txt",
      "--points " + data + "/colmap/points3D.txt --trajectory " + data + "/colmap/images.txt",
      "--points " + data + "/problem-bal.txt"};
  std::string bal_out;  // the last input's map
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string out = test::ScratchDir("fmt" + std::to_string(i));
    bal_out = out;
    const CliRun run = Navspace("build --unknown free " + inputs[i] + " --out " + out);
    ASSERT_EQ(run.status, 0) << inputs[i] << "\n" << run.output;
    const size_t n = ReadRegionsFile(out + "/regions.json").regions.size();
    // The ORB-SLAM, COLMAP and BAL files hold only observed points, so their maps can differ.
    if (i < 3) {
      EXPECT_EQ(n, ref_regions) << inputs[i];
    } else {
      EXPECT_GT(n, ref_regions / 2) << inputs[i];
    }
  }
  // A BAL problem through a pipe: read once, for its points and its cameras alike, the same map
  // as from the file. A pipe of points without poses is refused by name.
  const std::string piped = test::ScratchDir("fmt_bal_pipe");
  const CliRun pipe = Navspace("build --unknown free --points /dev/stdin --out " + piped,
                               "cat " + data + "/problem-bal.txt | ");
  ASSERT_EQ(pipe.status, 0) << pipe.output;
  const FreeSpaceMap from_pipe = ReadRegionsFile(piped + "/regions.json");
  const FreeSpaceMap from_file = ReadRegionsFile(bal_out + "/regions.json");
  ASSERT_EQ(from_pipe.regions.size(), from_file.regions.size());
  for (size_t r = 0; r < from_file.regions.size(); ++r) {
    EXPECT_EQ(from_pipe.regions[r].polytope.A(), from_file.regions[r].polytope.A()) << r;
    EXPECT_EQ(from_pipe.regions[r].polytope.b(), from_file.regions[r].polytope.b()) << r;
  }
  const CliRun no_poses =
      Navspace("build --points /dev/stdin --out " + piped + "/x", "cat " + data + "/points.xyz | ");
  EXPECT_NE(no_poses.status, 0) << no_poses.output;
  EXPECT_NE(no_poses.output.find("the format 'xyz' holds no poses"), std::string::npos)
      << no_poses.output;
  const CliRun given_bal =
      Navspace("build --unknown free --points-format bal --points /dev/stdin --out " + piped + "/z",
               "cat " + data + "/problem-bal.txt | ");
  EXPECT_EQ(given_bal.status, 0) << given_bal.output;
  // Without --trajectory a file or folder that holds no poses is refused by the option, before
  // it is read: a format given, or told from the file or the folder (COLMAP's images.txt is a
  // trajectory file of its own).
  for (const std::string& points :
       {"--points-format xyz --points " + data + "/points.xyz", "--points " + data + "/points.ply",
        "--points " + data + "/colmap"}) {
    const CliRun no_trajectory = Navspace("build " + points + " --out " + piped + "/y");
    EXPECT_EQ(no_trajectory.status, 2) << points << "\n" << no_trajectory.output;
    EXPECT_NE(no_trajectory.output.find("--trajectory is required unless --points is a BAL file"),
              std::string::npos)
        << points << "\n"
        << no_trajectory.output;
  }
}

// What most users have: demo-data's plain files (no observations), in the camera and in the
// robot body frame, and in a y-down map frame (as visual SLAM gives it), built under the default
// policy and evaluated against the truth: the same coverage each way.
TEST(Cli, PlainFilesKeepCoverage) {
  const std::string data = test::ScratchDir("plain_data");
  ASSERT_EQ(Navspace("demo-data --out " + data).status, 0);
  const std::string robot = test::ScratchDir("plain_robot");
  ASSERT_EQ(Navspace("demo-data --body-frame robot --out " + robot).status, 0);
  EXPECT_NE(Slurp(robot + "/trajectory_tum.txt").find("T_world_robot"), std::string::npos);
  const std::string y_down = test::ScratchDir("plain_y_down");
  ASSERT_EQ(Navspace("demo-data --map-frame y-down --out " + y_down).status, 0);
  EXPECT_NE(Slurp(y_down + "/truth.json").find("map_from_world"), std::string::npos);
  EXPECT_EQ(Navspace("demo-data --map-frame sideways --out " + y_down + "/x").status, 2);
  auto evaluate = [&](const std::string& dir, const std::string& expect_frame,
                      nlohmann::json* report) {
    const std::string out = test::ScratchDir("plain_map");
    const CliRun run = Navspace("build --points " + dir + "/points.ply --trajectory " + dir +
                                "/trajectory_tum.txt --out " + out);
    EXPECT_EQ(run.status, 0) << run.output;
    EXPECT_NE(run.output.find("body frame: " + expect_frame), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("viewers inferred by geometry"), std::string::npos) << run.output;
    *report = nlohmann::json::parse(Slurp(out + "/report.json"));
    EXPECT_EQ(Navspace("eval --map " + out + " --truth " + dir + "/truth.json").status, 0);
    return nlohmann::json::parse(Slurp(out + "/eval.json"));
  };
  nlohmann::json report;
  const nlohmann::json camera = evaluate(data, "camera", &report);
  const double c = camera.at("volume").at("coverage").get<double>();
  EXPECT_GE(c, 0.78);
  EXPECT_LE(camera.at("volume").at("unsafe_share").get<double>(), 0.02);
  EXPECT_GT(report["vertical"]["up"][2].get<double>(), 0.999);
  const nlohmann::json robot_eval = evaluate(robot, "robot", &report);
  EXPECT_NEAR(robot_eval.at("volume").at("coverage").get<double>(), c, 0.01);
  // Up estimated as -y; the truth's turn brings the map back for evaluation.
  const nlohmann::json turned = evaluate(y_down, "camera", &report);
  EXPECT_LT(report["vertical"]["up"][1].get<double>(), -0.999);
  EXPECT_NEAR(turned.at("volume").at("coverage").get<double>(), c, 0.01);
  EXPECT_LE(turned.at("volume").at("unsafe_share").get<double>(), 0.03);
}

// Options from a config file, a section per subcommand, land in report.json.
TEST(Cli, ConfigFileSetsOptions) {
  const std::string out = test::ScratchDir("config");
  const std::string cfg = test::WriteFile(
      out + "/navspace.ini", "[build]\nseed-spacing = 0.9\nk = 500\nno-segment = true\n");
  const CliRun run = Navspace("build --config " + cfg + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.output;
  const std::string report = Slurp(out + "/report.json");
  EXPECT_NE(report.find("\"seed_spacing\": 0.9"), std::string::npos) << report.substr(0, 2000);
  EXPECT_NE(report.find("\"k_nearest\": 500"), std::string::npos);
  EXPECT_NE(report.find("\"keep_seed_segment\": false"), std::string::npos);

  const std::string bad = test::WriteFile(out + "/bad.ini", "[build]\nk = zero\n");
  const CliRun failed = Navspace("build --config " + bad + " --out " + out + "/x");
  EXPECT_EQ(failed.status, 2) << failed.output;
  EXPECT_NE(failed.output.find("zero"), std::string::npos) << failed.output;
  EXPECT_EQ(Navspace("build --help").status, 0);

  // What CLI11 alone would skip silently: errors naming the file, the line and the reason.
  const std::pair<std::string, std::string> strict[] = {
      {"[build]\nseed-spacing = 0.9\nseed-spacin = 0.5\n",
       "strict.ini:3: unknown option 'seed-spacin' in [build]"},
      {"[build]\nseed_spacing = 0.5\n",
       "strict.ini:2: unknown option 'seed_spacing' in [build] (options are spelled as on the "
       "command line: seed-spacing)"},
      {"[build]\nseed-spacing 0.5\n", "strict.ini:2: expected 'name = value'"},
      {"[buld]\nk = 5\n", "strict.ini:1: unknown section [buld]: expected one of"},
      {"[build\nk = 5\n", "strict.ini:1: unclosed section"},
      {"\xEF\xBB\xBF[build]\nk = 5\n",
       "strict.ini:1: the config file starts with a byte order mark"},
      {std::string("[build]\nk = 5\n\x01\x02\x03\x00\xff", 17), "strict.ini:3: control characters"},
      {"k = 5\n", "strict.ini:1: option k outside any section"},
  };
  for (const auto& [text, says] : strict) {
    const std::string file = test::WriteFile(out + "/strict.ini", text);
    const CliRun r = Navspace("build --config " + file + " --out " + out + "/strict");
    EXPECT_EQ(r.status, 2) << text << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << text << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out + "/strict/report.json"));
  }
}

TEST(Cli, BadInputIsAClearErrorAndWritesNothing) {
  const std::string out = test::ScratchDir("bad");
  CliRun run =
      Navspace("build --points /nonexistent/map.ply --trajectory /nonexistent/t.txt --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/map.ply"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "regions.json"));

  const std::string bad_points = test::WriteFile(out + "/bad.xyz", "0 0 0\n1 2\n");
  const std::string traj = test::WriteFile(out + "/t.xyz", "0 0 0\n1 0 0\n");
  run = Navspace("build --points " + bad_points + " --trajectory " + traj +
                 " --points-format xyz "
                 "--trajectory-format xyz --out " +
                 out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("bad.xyz:2"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "report.json"));

  run = Navspace("build --k 0 --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("k_nearest = 0"), std::string::npos) << run.output;

  run = Navspace("build --seed-spacing banana --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("seed_spacing = banana"), std::string::npos) << run.output;

  run = Navspace("build --body-frame base_link --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("one of: auto, camera, robot"), std::string::npos) << run.output;
  run = Navspace("build --field-of-view 200 --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("0 < field_of_view_deg <= 180"), std::string::npos) << run.output;
  const std::string good_points =
      test::WriteFile(out + "/good.xyz", "0 1 0\n1 1 0\n2 1 0\n1 -1 0\n");
  run = Navspace("build --points " + good_points + " --trajectory " + traj +
                 " --trajectory-format xyz --body-frame camera --out " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("no pose of the trajectory has an orientation"), std::string::npos)
      << run.output;

  run = Navspace("eval --map " + out);
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("regions.json"), std::string::npos) << run.output;
}

// Hostile but realistic inputs on the demo-data files: each a clear exit 2 naming the problem
// (or exit 3 where nothing navigable can be built), nothing written; or a correct result.
TEST(Cli, HostileInputsAreClearErrors) {
  const std::string dir = test::ScratchDir("hostile");
  ASSERT_EQ(Navspace("demo-data --out " + dir + "/d").status, 0);
  const std::string pts = dir + "/d/points.xyz", tum = dir + "/d/trajectory_tum.txt";
  const std::string out = dir + "/out";
  auto expect = [&](const std::string& args, int status, const std::string& says) {
    const CliRun run = Navspace("build " + args + " --out " + out);
    EXPECT_EQ(run.status, status) << args << "\n" << run.output;
    EXPECT_NE(run.output.find(says), std::string::npos) << args << "\n" << run.output;
    EXPECT_FALSE(fs::exists(fs::path(out) / "regions.json")) << args;
  };
  const std::string points_and_tum = "--points " + pts + " --trajectory " + tum;
  // Coordinates beyond the supported extent (squared distances overflow at 1e154).
  test::WriteFile(dir + "/far.xyz", Slurp(pts) + "1.35e154 0 0\n");
  expect("--points " + dir + "/far.xyz --trajectory " + tum, 2,
         "beyond the 1e+15 navspace supports");
  test::WriteFile(dir + "/t200.xyz", "0 0 0\n1e200 0 0\n");
  expect("--points " + pts + " --trajectory " + dir + "/t200.xyz --trajectory-format xyz", 2,
         "trajectory pose 1");
  // One pose 1000 units away, and the whole trajectory shifted 1000 units.
  std::string jumped, shifted;
  {
    std::istringstream in(Slurp(tum));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream f(line);
      double v[8];
      for (double& x : v) f >> x;
      char buf[256];
      std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", v[0],
                    n == 60 ? 1000.0 : v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
      jumped += buf;
      std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", v[0],
                    v[1] + 1000.0, v[2], v[3], v[4], v[5], v[6], v[7]);
      shifted += buf;
      ++n;
    }
  }
  expect("--points " + pts + " --trajectory " + test::WriteFile(dir + "/jump.txt", jumped), 2,
         "trajectory pose 60 lies");
  expect("--points " + pts + " --trajectory " + test::WriteFile(dir + "/shift.txt", shifted), 2,
         "far from the map points");
  // Options the map cannot hold.
  expect(points_and_tum + " --seed-spacing 1e-3", 2, "1/50 of the map's local scale");
  expect(points_and_tum + " --free-cell 1e-3", 2, "finer cells take minutes and gigabytes");
  expect(points_and_tum + " --box-half-extent 1e-300", 2, "at least 1e-3 of the map's local");
  expect(points_and_tum + " --box-half-extent 5000", 2, "at most the extent of the map points");
  expect(points_and_tum + " --ceiling inf", 2, "ceiling_height = inf");
  expect(points_and_tum + " --ceiling 1e308", 2, "a finite height within 1e15");
  expect(points_and_tum + " --floor nan", 2, "floor_height = nan");
  expect(points_and_tum + " --floor 5", 2, "below the trajectory");
  expect(points_and_tum + " --ceiling -1", 2, "above the trajectory");
  expect(points_and_tum + " --up 1e308,1e308,1e308", 2, "vertical.up");
  // Every seed blocked: nothing navigable is a failure, with the reason.
  expect(points_and_tum + " --margin 1", 3, "a kept point lies within margin of the seed");
  // Dense lengths that would ask for minutes or gigabytes.
  expect("--dense --mls-radius 1000", 2, "at most 2000 points within the radius");
  expect("--dense --edge-spacing 1e-7", 2, "at most 1e+07 points on the mesh edges");
  expect("--dense --leaf 1e-300", 2, "PCL's voxel grid holds at most 2^31 cells");
  expect("--dense --leaf 1e-5", 2, "PCL's voxel grid holds at most 2^31 cells");
  // An evaluation cell so fine its cells would not fit in memory.
  ASSERT_EQ(Navspace("build --out " + dir + "/m").status, 0);
  const CliRun cell = Navspace("eval --map " + dir + "/m --cell 1e-6");
  EXPECT_EQ(cell.status, 2) << cell.output;
  EXPECT_NE(cell.output.find("at most 2e5 cells along the walls"), std::string::npos)
      << cell.output;
  // A pipe is read once: with its format given or detected from the same bytes, for points and
  // trajectory alike (PLY included, a binary format).
  const CliRun piped = Navspace("build --points /dev/stdin --points-format xyz --trajectory " +
                                    tum + " --out " + out + "/pipe",
                                "cat " + pts + " | ");
  EXPECT_EQ(piped.status, 0) << piped.output;
  EXPECT_NE(piped.output.find("4656 points"), std::string::npos) << piped.output;
  for (const std::string& file : {pts, fs::path(pts).replace_extension(".ply").string()}) {
    const CliRun unnamed =
        Navspace("build --points /dev/stdin --trajectory " + tum + " --out " + out + "/pipe2",
                 "cat " + file + " | ");
    EXPECT_EQ(unnamed.status, 0) << unnamed.output;
    EXPECT_NE(unnamed.output.find("4656 points"), std::string::npos) << unnamed.output;
  }
  const CliRun traj_pipe =
      Navspace("build --points " + pts + " --trajectory /dev/stdin --out " + out + "/pipe3",
               "cat " + tum + " | ");
  EXPECT_EQ(traj_pipe.status, 0) << traj_pipe.output;
  EXPECT_NE(traj_pipe.output.find("167 regions"), std::string::npos) << traj_pipe.output;
  // A file whose lines end in lone CRs reads whole.
  std::string cr = Slurp(pts);
  for (char& c : cr) {
    if (c == '\n') c = '\r';
  }
  const CliRun run = Navspace("build --points " + test::WriteFile(dir + "/cr.xyz", cr) +
                              " --trajectory " + tum + " --out " + out);
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("4656 points"), std::string::npos) << run.output;
}

// Hostile inputs found by a second round of probes: a config read from a pipe applies (it is
// read once), a device as config or as points is refused at once, an option twice in a config names
// both lines, a pipe cannot be both points and trajectory, an output folder that cannot be created
// is named in a clean message, and far goals, huge radii and time limits are refused before
// planning.
TEST(Cli, HostileInputsSecondRound) {
  const std::string dir = test::ScratchDir("hostile2");
  ASSERT_EQ(Navspace("demo-data --out " + dir + "/d").status, 0);
  const std::string pts = dir + "/d/points.xyz", tum = dir + "/d/trajectory_tum.txt";
  const std::string inputs = " --points " + pts + " --trajectory " + tum;
  const CliRun piped = Navspace("--config /dev/stdin build" + inputs + " --out " + dir + "/m1",
                                "printf '[build]\\nseed-spacing = 0.5\\n' | ");
  EXPECT_EQ(piped.status, 0) << piped.output;
  EXPECT_NE(piped.output.find("68 regions"), std::string::npos) << piped.output;
  const CliRun device = Navspace("--config /dev/zero build" + inputs + " --out " + dir + "/m2");
  EXPECT_EQ(device.status, 2) << device.output;
  EXPECT_NE(device.output.find("over 1 MiB"), std::string::npos) << device.output;
  const CliRun zeros = Navspace("build --points-format xyz --points /dev/zero --trajectory " + tum +
                                " --out " + dir + "/m5");
  EXPECT_EQ(zeros.status, 2) << zeros.output;
  EXPECT_NE(zeros.output.find("control byte 0x00 in the text"), std::string::npos) << zeros.output;
  test::WriteFile(dir + "/twice.ini", "[build]\nseed-spacing = 0.5\nseed-spacing = 0.6\n");
  const CliRun twice =
      Navspace("--config " + dir + "/twice.ini build" + inputs + " --out " + dir + "/m3");
  EXPECT_EQ(twice.status, 2) << twice.output;
  EXPECT_NE(twice.output.find("twice.ini:3: option 'seed-spacing' in [build] is given twice"),
            std::string::npos)
      << twice.output;
  const CliRun both =
      Navspace("build --points /dev/stdin --trajectory /dev/stdin --out " + dir + "/m4",
               "cat " + pts + " | ");
  EXPECT_EQ(both.status, 2) << both.output;
  EXPECT_NE(both.output.find("gives its bytes once"), std::string::npos) << both.output;
  // /proc refuses new folders even to root.
  const CliRun proc = Navspace("build" + inputs + " --out /proc/navspace_x");
  EXPECT_EQ(proc.status, 2) << proc.output;
  EXPECT_NE(proc.output.find("(/proc/navspace_x: No such file or directory)"), std::string::npos)
      << proc.output;
  for (const char c : proc.output) {
    EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7f)) << "a byte " << static_cast<int>(c);
  }
  ASSERT_EQ(Navspace("build" + inputs + " --out " + dir + "/m").status, 0);
  const std::string plan = "plan --map " + dir + "/m --out " + dir + "/p ";
  const CliRun far = Navspace(plan + "--goal 1e308,0,0");
  EXPECT_EQ(far.status, 2) << far.output;
  EXPECT_NE(far.output.find("within 1e15 of the origin"), std::string::npos) << far.output;
  EXPECT_EQ(Navspace(plan + "--robot-radius 1e308").status, 2);
  EXPECT_EQ(Navspace(plan + "--planner rrtstar --time 1e10").status, 2);
  const CliRun wide = Navspace(plan + "--robot-radius 1000");
  EXPECT_EQ(wide.status, 3) << wide.output;
  EXPECT_EQ(wide.output.find("region -1"), std::string::npos) << wide.output;
}

// A third round: random bytes from a device and a file that is not what its explicit format
// says are refused after their first 64 KiB, not after a gigabyte; a config value that is not a
// number names the file and line (CLI11's conversions and our own); absurd tile sizes are
// refused.
TEST(Cli, HostileInputsThirdRound) {
  const std::string dir = test::ScratchDir("hostile3");
  ASSERT_EQ(Navspace("demo-data --out " + dir + "/d").status, 0);
  const std::string pts = dir + "/d/points.xyz", tum = dir + "/d/trajectory_tum.txt";
  const std::string inputs = " --points " + pts + " --trajectory " + tum;
  // Random bytes (a fixed draw, from a pipe) in every explicit format: refused by their first
  // 64 KiB. (/dev/urandom's first line alone is short and clean one time in twenty.)
  {
    std::mt19937_64 rng(3);
    std::string bytes(4u << 20, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
    test::WriteFile(dir + "/random.bin", bytes);
  }
  for (const char* format : {"xyz", "ply", "pcd", "orbslam", "bal", "colmap"}) {
    const CliRun random =
        Navspace(std::string("build --points-format ") + format +
                     " --points /dev/stdin --trajectory " + tum + " --out " + dir + "/m1",
                 "cat " + dir + "/random.bin | ");
    EXPECT_EQ(random.status, 2) << random.output;
    const std::string why = std::string(format) == "ply"
                                ? "/dev/stdin:1: not a PLY file (it does not begin with 'ply')"
                                : ": binary or random data";
    EXPECT_NE(random.output.find(why), std::string::npos) << format << ": " << random.output;
  }
  // 40 MB of text named as PLY: refused by its first bytes.
  {
    std::string big(40u << 20, '1');
    for (std::size_t i = 80; i < big.size(); i += 81) big[i] = '\n';
    test::WriteFile(dir + "/big.txt", big);
  }
  const CliRun not_ply = Navspace("build --points-format ply --points " + dir +
                                  "/big.txt --trajectory " + tum + " --out " + dir + "/m2");
  EXPECT_EQ(not_ply.status, 2) << not_ply.output;
  EXPECT_NE(not_ply.output.find("big.txt:1: not a PLY file (it does not begin with 'ply')"),
            std::string::npos)
      << not_ply.output;
  test::WriteFile(dir + "/word.ini", "[build]\n# spacing\nseed-spacing = abc\n");
  const CliRun word =
      Navspace("--config " + dir + "/word.ini build" + inputs + " --out " + dir + "/m3");
  EXPECT_EQ(word.status, 2) << word.output;
  EXPECT_NE(word.output.find("word.ini:3): seed_spacing = abc"), std::string::npos) << word.output;
  test::WriteFile(dir + "/threads.ini", "[build]\nthreads = 1.5\n");
  const CliRun threads =
      Navspace("--config " + dir + "/threads.ini build" + inputs + " --out " + dir + "/m4");
  EXPECT_EQ(threads.status, 2) << threads.output;
  EXPECT_NE(threads.output.find("threads.ini:2: Could not convert: --threads = 1.5"),
            std::string::npos)
      << threads.output;
  // The command line overrides the file, and its own errors name no file.
  const CliRun over = Navspace("--config " + dir + "/word.ini build" + inputs +
                               " --seed-spacing xyz --out " + dir + "/m5");
  EXPECT_EQ(over.status, 2) << over.output;
  EXPECT_NE(over.output.find("bad option: seed_spacing = xyz"), std::string::npos) << over.output;
  const CliRun tiles = Navspace("build" + inputs + " --tile-size 1e-300 --out " + dir + "/m6");
  EXPECT_EQ(tiles.status, 2) << tiles.output;
  EXPECT_NE(tiles.output.find("vertical.tile_size = 1e-300"), std::string::npos) << tiles.output;
}

// A fourth round: huge and half-binary files, random bytes through an auto-detected pipe, PCD
// "no return" points, a trajectory in another frame.
TEST(Cli, HostileInputsFourthRound) {
  const std::string dir = test::ScratchDir("hostile4");
  ASSERT_EQ(Navspace("demo-data --out " + dir + "/d").status, 0);
  const std::string pts = dir + "/d/points.xyz", tum = dir + "/d/trajectory_tum.txt";
  const std::string out = " --out " + dir + "/m";
  // A valid start, then zeros (a sparse or broken copy): refused where the zeros begin, after
  // reading that far only. Then a 5 GiB sparse file: refused by its size, before any read.
  {
    std::string text = Slurp(pts);
    while (text.size() < (3u << 20)) text += Slurp(pts);
    const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    test::WriteFile(dir + "/zeros.xyz", text + std::string(1u << 20, '\0'));
    const CliRun zeros = Navspace("build --points " + dir + "/zeros.xyz --trajectory " + tum + out);
    EXPECT_EQ(zeros.status, 2) << zeros.output;
    EXPECT_NE(zeros.output.find("zeros.xyz:" + std::to_string(lines + 1) +
                                ": control byte 0x00 in the text"),
              std::string::npos)
        << zeros.output;
    test::WriteFile(dir + "/huge.xyz", text);
    std::filesystem::resize_file(dir + "/huge.xyz", std::uintmax_t{5} << 30);
    const CliRun huge = Navspace("build --points " + dir + "/huge.xyz --trajectory " + tum + out);
    EXPECT_EQ(huge.status, 2) << huge.output;
    EXPECT_NE(huge.output.find("the file has 5.0 GiB, beyond the 4.0 GiB navspace reads"),
              std::string::npos)
        << huge.output;
    std::filesystem::remove(dir + "/huge.xyz");
  }
  // Random bytes through a pipe with the format left to detection: refused by the first 64 KiB
  // (a short clean first line used to let it through to a 1 GiB read).
  {
    std::mt19937_64 rng(5);
    std::string bytes(2u << 20, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
    for (std::size_t i = 0; i < 8; ++i) bytes[i] = "1 2 3\n4 "[i];  // a clean first line
    test::WriteFile(dir + "/random.bin", bytes);
  }
  const CliRun random = Navspace("build --points /dev/stdin --trajectory " + tum + out,
                                 "cat " + dir + "/random.bin | ");
  EXPECT_EQ(random.status, 2) << random.output;
  EXPECT_NE(random.output.find("/dev/stdin:2: control byte"), std::string::npos) << random.output;
  // PCD "no return" points are dropped, as documented, and said so: on the terminal and in
  // report.json.
  {
    std::string body = Slurp(dir + "/d/points.pcd");
    const std::size_t data = body.find("DATA ascii\n");
    ASSERT_NE(data, std::string::npos);
    const int n = std::stoi(body.substr(body.find("POINTS ") + 7));
    std::string header = body.substr(0, data);
    for (const char* key : {"WIDTH ", "POINTS "}) {
      const std::size_t at = header.find(key) + std::strlen(key);
      header.replace(at, header.find('\n', at) - at, std::to_string(n + 3));
    }
    test::WriteFile(dir + "/nan.pcd",
                    header + body.substr(data) + "nan nan nan\nnan 0 0\n1 nan 2\n");
  }
  const CliRun nan = Navspace("build --points " + dir + "/nan.pcd --trajectory " + tum + out);
  ASSERT_EQ(nan.status, 0) << nan.output;
  EXPECT_NE(nan.output.find("nan.pcd: 3 points with a NaN coordinate dropped"), std::string::npos)
      << nan.output;
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir + "/m/report.json"))["inputs"]["points_dropped_nan"],
            3);
  // A trajectory shifted out of the points' box but within their extent (a frame or offset
  // mix-up): built, with a warning on the terminal and in report.json. Beyond the extent it is
  // refused (HostileInputsAreClearErrors).
  {
    std::istringstream in(Slurp(tum));
    std::ostringstream shifted;
    shifted.precision(17);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream w(line);
      double v[8];
      for (double& x : v) w >> x;
      shifted << v[0] << " " << v[1] << " " << v[2] << " " << v[3] + 6.0;
      for (int i = 4; i < 8; ++i) shifted << " " << v[i];
      shifted << "\n";
    }
    test::WriteFile(dir + "/shifted.txt", shifted.str());
  }
  const CliRun shifted =
      Navspace("build --points " + pts + " --trajectory " + dir + "/shifted.txt" + out);
  EXPECT_NE(shifted.output.find("warning: 225 of 225 trajectory poses lie outside the map "
                                "points' box"),
            std::string::npos)
      << shifted.output;
  if (shifted.status == 0) {
    EXPECT_EQ(nlohmann::json::parse(Slurp(dir + "/m/report.json"))["warnings"].size(), 1u);
  }
  // The unshifted one has none.
  const CliRun plain = Navspace("build --points " + pts + " --trajectory " + tum + out);
  ASSERT_EQ(plain.status, 0) << plain.output;
  EXPECT_EQ(plain.output.find("warning:"), std::string::npos) << plain.output;
  EXPECT_TRUE(nlohmann::json::parse(Slurp(dir + "/m/report.json"))["warnings"].empty());
}

// navspace build --dense and navspace regulate: the clouds, the mesh, the panels, the report
// with its per-step times and the distances to the true walls.
TEST(Cli, DenseReconstructionOnTheBuiltInWorld) {
  const std::string out = test::ScratchDir("dense");
  const CliRun run = Navspace("build --dense --pcd --out " + out);
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("smoothing (MLS)"), std::string::npos) << run.output;
  for (const char* f : {"regulated.ply", "refined.ply", "refined_mesh.ply", "regulated.pcd",
                        "refined.pcd", "dense_panels.svg", "dense_report.json", "report.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(Slurp(out + "/dense_report.json"));
  EXPECT_EQ(j["format"], "navspace.dense/1");
  EXPECT_GT(j["counts"]["regulated"].get<int>(), 1000);
  EXPECT_GT(j["counts"]["refined"].get<int>(), j["counts"]["after_voxel_grid"].get<int>());
  const auto& d = j["distance_to_true_walls"];
  EXPECT_LT(d["refined"]["mean"].get<double>(), d["raw"]["mean"].get<double>());
  EXPECT_LT(d["regulated"]["p95"].get<double>(), d["raw"]["p95"].get<double>());
  EXPECT_GT(j["timings_s"]["total"].get<double>(), 0.0);

  // The same from the map folder, with steps switched off.
  const std::string again = test::ScratchDir("regulate");
  const CliRun r =
      Navspace("regulate --map " + out + " --out " + again + " --no-smooth --no-interpolate");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json k = nlohmann::json::parse(Slurp(again + "/dense_report.json"));
  EXPECT_EQ(k["counts"]["after_interpolation"], k["counts"]["after_voxel_grid"]);
  EXPECT_EQ(k["counts"]["refined"], k["counts"]["after_voxel_grid"]);
  EXPECT_EQ(Navspace("regulate --map " + out + " --leaf -1").status, 2);
  EXPECT_EQ(Navspace("regulate --map " + out + "/missing").status, 2);
}

// A build replaces a map folder whole: nothing changes until everything is computed, files of
// an earlier build that this one does not write are removed, and the inputs are found from any
// working folder.
TEST(Cli, MapFolderIsReplacedWholeAndFindsItsInputs) {
  const std::string data = test::ScratchDir("replace_data");
  ASSERT_EQ(Navspace("demo-data --out " + data).status, 0);
  const std::string map = test::ScratchDir("replace_map");
  const std::string inputs =
      " --points " + data + "/points.ply --trajectory " + data + "/trajectory_tum.txt";
  CliRun run = Navspace("build --dense --pcd" + inputs + " --out " + map);
  ASSERT_EQ(run.status, 0) << run.output;
  for (const char* f : {"refined.ply", "refined.pcd", "dense_report.json"})
    EXPECT_TRUE(fs::exists(fs::path(map) / f)) << f;
  // Paths relative to the map folder: run from elsewhere, regulate still reads the raw points.
  const nlohmann::json report = nlohmann::json::parse(Slurp(map + "/report.json"));
  EXPECT_EQ(report["inputs"]["points"], "../replace_data/points.ply");
  run = Navspace("regulate --map " + map, "cd / && ");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("dense reconstruction: 4656 raw"), std::string::npos) << run.output;
  EXPECT_FALSE(
      fs::exists(fs::path(map) / "refined.pcd"));  // regulate without --pcd replaces the dense set
#ifdef NAVSPACE_WITH_PLAN
  run = Navspace("plan --map " + map, "cd / && ");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(
      nlohmann::json::parse(Slurp(map + "/path.json"))["clearance_source"].get<std::string>().find(
          "replace_data/points.ply"),
      std::string::npos);
#endif
  test::WriteFile(map + "/path.json", "{}");
  test::WriteFile(map + "/eval.json", "{}");
  // A killed run's staging folder (its process gone) is cleared by the next run.
  fs::create_directories(fs::path(map) / ".navspace-staging.2147483646");

  // A build that fails (nothing navigable) leaves the folder as it was.
  const std::string before = Slurp(map + "/regions.json");
  run = Navspace("build" + inputs + " --margin 1e6 --out " + map);
  EXPECT_EQ(run.status, 3) << run.output;
  EXPECT_EQ(Slurp(map + "/regions.json"), before);
  EXPECT_TRUE(fs::exists(fs::path(map) / "refined.ply"));

  // A build without --dense removes the dense files, the old path and evaluation.
  run = Navspace("build --unknown free" + inputs + " --out " + map);
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(Slurp(map + "/regions.json"), before);
  for (const char* f : {"refined.ply", "regulated.ply", "refined_mesh.ply", "dense_panels.svg",
                        "dense_report.json", "path.json", "eval.json"}) {
    EXPECT_FALSE(fs::exists(fs::path(map) / f)) << f;
  }
  for (const auto& entry : fs::directory_iterator(map)) {
    EXPECT_EQ(entry.path().filename().string().rfind(".navspace", 0), std::string::npos)
        << entry.path();
  }

  // An output folder that cannot be written fails before anything is computed.
  run = Navspace("build --out " + data + "/points.ply");
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("a folder (this is a file)"), std::string::npos) << run.output;
  run = Navspace("build --out " + data + "/points.ply/sub");
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("points.ply is a file"), std::string::npos) << run.output;
  run = Navspace("build --out ''");
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("an output folder"), std::string::npos) << run.output;
  // A build that fails leaves no folder it created.
  run = Navspace("build --points /nonexistent.ply --trajectory /nonexistent.txt --out " + map +
                 "/new/deeper");
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_FALSE(fs::exists(fs::path(map) / "new"));
}

#ifdef NAVSPACE_WITH_PLAN
// navspace plan on the built-in world: defaults (far-apart poses), path.json, picture, the FCL
// figures; every planner; a start outside every region; bad options.
// plan --optimize: a timed trajectory through the region graph's regions, as JSON (pieces with
// their control points and regions), as CSV samples within the limits, and as pictures.
TEST(Cli, PlanOptimizeWritesATimedTrajectory) {
  const std::string out = test::ScratchDir("plan_optimize");
  ASSERT_EQ(Navspace("build --out " + out).status, 0);
  EXPECT_EQ(Navspace("plan --map " + out + " --optimize --planner prm").status, 2);
  EXPECT_EQ(Navspace("plan --map " + out + " --optimize --continuity 7").status, 2);
  EXPECT_EQ(Navspace("plan --map " + out + " --optimize --vmax -1").status, 2);
  const CliRun run =
      Navspace("plan --map " + out + " --robot-radius 0.05 --optimize --vmax 1 --amax 0.8");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("trajectory: "), std::string::npos) << run.output;
  const nlohmann::json t = nlohmann::json::parse(Slurp(out + "/trajectory.json"));
  EXPECT_EQ(t["format"], "navspace.trajectory/1");
  EXPECT_EQ(t["status"], "solved");
  EXPECT_EQ(t["degree"], 5);
  ASSERT_GE(t["pieces"].size(), 3u);
  EXPECT_EQ(t["pieces"][0]["control_points"].size(), 6u);
  const nlohmann::json path = nlohmann::json::parse(Slurp(out + "/path.json"));
  ASSERT_EQ(path["regions"].size(), t["pieces"].size());
  for (size_t k = 0; k < t["pieces"].size(); ++k) {
    EXPECT_EQ(t["pieces"][k]["region"], path["regions"][k]);
  }
  EXPECT_LE(t["peak_speed"].get<double>(), 1.0);
  // The CSV: a header, samples every 0.01 s to the end, every speed within the limit.
  std::istringstream csv(Slurp(out + "/trajectory.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,x,y,z,vx,vy,vz,ax,ay,az");
  int rows = 0;
  double last_t = 0.0;
  while (std::getline(csv, line)) {
    double v[10];
    char comma;
    std::istringstream in(line);
    in >> v[0];
    for (int k = 1; k < 10; ++k) in >> comma >> v[k];
    ASSERT_TRUE(in) << line;
    EXPECT_LE(std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6]), 1.0 + 1e-6) << line;
    EXPECT_LE(std::sqrt(v[7] * v[7] + v[8] * v[8] + v[9] * v[9]), 0.8 + 1e-6) << line;
    last_t = v[0];
    ++rows;
  }
  EXPECT_NEAR(last_t, t["duration"].get<double>(), 1e-6);
  EXPECT_GE(rows, static_cast<int>(t["duration"].get<double>() / 0.01));
  EXPECT_NE(Slurp(out + "/trajectory_profile.svg").find("dashed: the limit"), std::string::npos);
  EXPECT_NE(Slurp(out + "/top_view_path.svg").find("optimized trajectory"), std::string::npos);
  // A new build of the folder removes the trajectory of the old map.
  ASSERT_EQ(Navspace("build --out " + out).status, 0);
  EXPECT_FALSE(fs::exists(fs::path(out) / "trajectory.json"));
}

TEST(Cli, PlanOnTheBuiltInWorld) {
  const std::string map = test::ScratchDir("plan_map");
  ASSERT_EQ(Navspace("build --out " + map).status, 0);
  const CliRun run = Navspace("plan --map " + map);
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("minimum clearance"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(fs::path(map) / "top_view_path.svg"));
  const nlohmann::json j = nlohmann::json::parse(Slurp(map + "/path.json"));
  EXPECT_EQ(j["format"], "navspace.path/1");
  EXPECT_EQ(j["status"], "solved");
  ASSERT_GE(j["waypoints"].size(), 2u);
  EXPECT_GT(j["length"].get<double>(), 5.0);  // across the loop
  EXPECT_GT(j["min_clearance_kept_points"].get<double>(), 0.0);
  EXPECT_TRUE(j["free_of_kept_points_by_fcl"].get<bool>());
  EXPECT_NE(j["clearance_source"].get<std::string>().find("built-in world"), std::string::npos);
  // The raw points hold the kept ones: no farther from the path.
  EXPECT_LE(j["min_clearance_raw_points"].get<double>(),
            j["min_clearance_kept_points"].get<double>());
  // Without report.json the kept points stand in for the raw ones, with the same clearance.
  const std::string bare = test::ScratchDir("plan_map_bare");
  fs::copy(map, bare, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove(fs::path(bare) / "report.json");
  const CliRun bare_run = Navspace("plan --map " + bare);
  ASSERT_EQ(bare_run.status, 0) << bare_run.output;
  const nlohmann::json b = nlohmann::json::parse(Slurp(bare + "/path.json"));
  EXPECT_EQ(b["status"], "solved");
  EXPECT_EQ(b["waypoints"], j["waypoints"]);
  EXPECT_NE(b["clearance_source"].get<std::string>().find(
                "kept points (the map folder has no report.json)"),
            std::string::npos)
      << b["clearance_source"];
  EXPECT_EQ(b["min_clearance_raw_points"], b["min_clearance_kept_points"]);
  EXPECT_EQ(b["min_clearance_kept_points"], j["min_clearance_kept_points"]);
  // A report.json naming a world there is none of: the kept points again, and why.
  nlohmann::json report = nlohmann::json::parse(Slurp(map + "/report.json"));
  report["inputs"]["world"] = "nowhere";
  test::WriteFile(bare + "/report.json", report.dump());
  const CliRun unknown_world = Navspace("plan --map " + bare);
  ASSERT_EQ(unknown_world.status, 0) << unknown_world.output;
  const nlohmann::json u = nlohmann::json::parse(Slurp(bare + "/path.json"));
  EXPECT_NE(u["clearance_source"].get<std::string>().find(
                "kept points (the raw input could not be used: "),
            std::string::npos)
      << u["clearance_source"];
  EXPECT_NE(u["clearance_source"].get<std::string>().find("nowhere"), std::string::npos)
      << u["clearance_source"];
  EXPECT_EQ(u["waypoints"], j["waypoints"]);

  for (const char* planner : {"rrtconnect", "prm"}) {
    const std::string out = test::ScratchDir(std::string("plan_") + planner);
    const CliRun r = Navspace("plan --map " + map + " --planner " + planner +
                              " --robot-radius 0.05 --time 2 --out " + out);
    ASSERT_EQ(r.status, 0) << planner << "\n" << r.output;
    const nlohmann::json p = nlohmann::json::parse(Slurp(out + "/path.json"));
    EXPECT_EQ(p["status"], "solved") << planner;
    EXPECT_GE(p["min_clearance_kept_points"].get<double>(), 0.05 - 1e-9) << planner;
  }

  const std::string out = test::ScratchDir("plan_outside");
  const CliRun outside = Navspace("plan --map " + map + " --start 100,100,1 --out " + out);
  EXPECT_EQ(outside.status, 3) << outside.output;
  EXPECT_NE(outside.output.find("nearest is region"), std::string::npos) << outside.output;
  const nlohmann::json o = nlohmann::json::parse(Slurp(out + "/path.json"));
  EXPECT_EQ(o["status"], "start outside every region");
  EXPECT_GT(o["nearest_region"]["distance"].get<double>(), 80.0);

  EXPECT_EQ(Navspace("plan --map " + map + " --planner astar").status, 2);
  EXPECT_EQ(Navspace("plan --map " + map + " --start 1,2").status, 2);
  EXPECT_EQ(Navspace("plan --map " + map + " --robot-radius -1").status, 2);
  EXPECT_EQ(Navspace("plan --map " + map + "/missing").status, 2);
}
#endif

TEST(Cli, ExportWritesWhatNavStacksLoad) {
  const std::string map = test::ScratchDir("export_map");
  ASSERT_EQ(Navspace("build --out " + map).status, 0);
  const std::string out = test::ScratchDir("export_out");
#ifdef NAVSPACE_WITH_PLAN
  const std::string formats = "occupancy-grid,octomap,obj,ply,graph";
#else
  const std::string formats = "occupancy-grid,obj,ply,graph";
#endif
  const CliRun run =
      Navspace("export --map " + map + " --format " + formats + " --robot-radius 0.1 --out " + out);
  ASSERT_EQ(run.status, 0) << run.output;
  for (const char* f : {"map.pgm", "map.yaml", "map.json", "regions.obj", "regions.mtl",
                        "graph.json", "region_meshes/region_0.ply"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
#ifdef NAVSPACE_WITH_PLAN
  EXPECT_GT(fs::file_size(fs::path(out) / "free_space.bt"), 10000u);
#endif
  EXPECT_NE(Slurp(out + "/map.yaml").find("image: map.pgm"), std::string::npos);
  const nlohmann::json grid = nlohmann::json::parse(Slurp(out + "/map.json"));
  EXPECT_GT(grid["free_cells"].get<int>(), 1000);
  EXPECT_EQ(grid["robot_radius"].get<double>(), 0.1);
  // Again into the same folder, fewer formats: replaced, nothing half-written.
  const CliRun again =
      Navspace("export --map " + map + " --format ply --format graph --out " + out);
  ASSERT_EQ(again.status, 0) << again.output;
  size_t meshes = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "region_meshes"))
    meshes += !!e.is_regular_file();
  EXPECT_EQ(meshes, nlohmann::json::parse(Slurp(map + "/regions.json"))["regions"].size());

  // Bad options: exit 2, a message, nothing written.
  const std::string bad = test::ScratchDir("export_bad");
  for (const std::string& args :
       {"--format shapefile", "--format occupancy-grid --band 2,1",
        "--format occupancy-grid --band 1", "--format occupancy-grid --resolution 0",
        "--format occupancy-grid --resolution 1e-7", "--format graph --robot-radius -1",
        "--format occupancy-grid --name a/b"}) {
    const CliRun r = Navspace("export --map " + map + " " + args + " --out " + bad);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_TRUE(fs::is_empty(bad)) << args;
  }
  EXPECT_EQ(Navspace("export --map " + map + "/missing --format graph --out " + bad).status, 2);
}

// build --follow replays the input keyframe by keyframe through the incremental builder: the
// built-in world (observations), the same world as plain files (arrival by distance) and the
// real ORB-SLAM2 map; each final map equal to the batch build under the options the stream fixed.
TEST(Cli, FollowReplaysKeyframesAndEqualsTheBatchBuild) {
  const std::string data = test::ScratchDir("follow_data");
  ASSERT_EQ(Navspace("demo-data --out " + data).status, 0);
  std::vector<std::string> inputs = {"--follow-every 25",
                                     "--points " + data + "/points.ply --trajectory " + data +
                                         "/trajectory_tum.txt --follow-every 40 --warmup 30"};
  const std::string shared = test::SharedDataDir();
  if (!shared.empty()) {
    const std::string orb = shared + "/orbslam2_mono_keyframes_mappoints";
    // Few keyframes an update: replays chain over many updates, through moving floors,
    // ceilings and frontier walls.
    inputs.push_back("--points " + orb + "/MapPointsInKeyFrames.txt --trajectory " + orb +
                     "/KeyFrameTrajectory.txt --follow-every 3");
    // Every seed's box holds the whole map there, so new points land in every box: most regions
    // are replayed against them, not inflated again.
    inputs.push_back("--points " + orb + "/MapPointsInKeyFrames.txt --trajectory " + orb +
                     "/KeyFrameTrajectory.txt --follow-every 4 --unknown free");
  }
  for (const std::string& in : inputs) {
    const std::string out = test::ScratchDir("follow_out");
    const CliRun run = Navspace("build --follow " + in + " --out " + out);
    ASSERT_EQ(run.status, 0) << in << "\n" << Tail(run.output);
    EXPECT_NE(run.output.find("equal to the batch build with the fixed options: yes"),
              std::string::npos)
        << Tail(run.output);
    EXPECT_NE(run.output.find("keyframe "), std::string::npos);
    const nlohmann::json r = nlohmann::json::parse(Slurp(out + "/report.json"));
    EXPECT_TRUE(r["follow"]["equals_batch"].get<bool>()) << in;
    EXPECT_GE(r["follow"]["updates"].size(), 3u) << in;
    EXPECT_TRUE(r["certificate"]["all_certified"].get<bool>()) << in;
    int replayed = 0, reused = 0;
    for (const nlohmann::json& u : r["follow"]["updates"]) {
      replayed += u["replayed"].get<int>();
      reused += u["reused"].get<int>();
      EXPECT_GE(u["stages_s"]["inflation"].get<double>(), 0.0);
    }
    EXPECT_GT(r["follow"]["median_stages_s"]["filter"].get<double>(), 0.0) << in;
    if (in.find("--unknown free") != std::string::npos) {
      EXPECT_GT(replayed, reused / 2) << in;
    }
    if (in.find("--follow-every 3") != std::string::npos) {
      EXPECT_GT(replayed, 100) << in;
      // The live map holds its up, floor and ceiling while their fit wavers (about half the
      // updates moved them all the same here; the report says which did).
      int moved = 0;
      for (const nlohmann::json& u : r["follow"]["updates"]) {
        moved += u["structure_changed"].get<bool>() ? 1 : 0;
      }
      EXPECT_LT(moved, static_cast<int>(r["follow"]["updates"].size()) - 10) << moved;
      EXPECT_GT(moved, 0);
    }
  }
  EXPECT_EQ(Navspace("build --follow --follow-every 0 --out " + test::ScratchDir("f0")).status, 2);
  EXPECT_EQ(Navspace("build --follow --warmup -3 --out " + test::ScratchDir("f1")).status, 2);
}

}  // namespace
}  // namespace navspace
