#include "batch/slurm.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rfeps::batch {
namespace {

SlurmOptions options() {
  SlurmOptions o;
  o.rfeps = "/opt/rfeps/bin/rfeps";
  o.manifest = "/data/m.json";
  o.config = "/data/it's.json";
  o.out = "/shared/sweep";
  o.job_name = "rfeps-smoke";
  o.tasks = 8;
  o.cpus_per_task = 4;
  return o;
}

TEST(Slurm, SweepScriptIsAJobArrayOfShards) {
  SlurmOptions o = options();
  o.partition = "cpu";
  o.time = "2:00:00";
  const std::string s = slurm_sweep_script(o);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  for (const char* line :
       {"#SBATCH --array=0-7\n", "#SBATCH --cpus-per-task=4\n", "#SBATCH --partition=cpu\n", "#SBATCH --time=2:00:00\n",
        "#SBATCH --job-name=rfeps-smoke\n", "#SBATCH --output=/shared/sweep/slurm/logs/sweep-%A_%a.out\n",
        "exec /opt/rfeps/bin/rfeps batch --manifest /data/m.json --config '/data/it'\\''s.json' --out /shared/sweep",
        "--shard \"${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT:-8}\" --jobs \"${SLURM_CPUS_PER_TASK:-4}\" --omp-threads 1\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line << "\n" << s;
  // No partition or time line unless given.
  const std::string plain = slurm_sweep_script(options());
  EXPECT_EQ(plain.find("--partition"), std::string::npos);
  EXPECT_EQ(plain.find("--time"), std::string::npos);
  const std::string r = slurm_report_script(o);
  EXPECT_NE(r.find("exec /opt/rfeps/bin/rfeps report /shared/sweep --html\n"), std::string::npos) << r;
  EXPECT_NE(r.find("#SBATCH --job-name=rfeps-smoke-report\n"), std::string::npos);
  EXPECT_EQ(r.find("--array"), std::string::npos);
}

TEST(Slurm, BadOptionsAreNamed) {
  const auto bad = [](auto change, const std::string& expected) {
    SlurmOptions o = options();
    change(o);
    test::expect_error([&] { validate(o); }, {expected});
  };
  bad([](SlurmOptions& o) { o.tasks = 0; }, "--tasks must be at least 1");
  bad([](SlurmOptions& o) { o.cpus_per_task = 0; }, "--cpus-per-task must be at least 1");
  bad([](SlurmOptions& o) { o.out = "relative/dir"; }, "--out 'relative/dir' must be an absolute path");
  bad([](SlurmOptions& o) { o.out = "/a b"; }, "--out '/a b': SLURM's #SBATCH lines cannot carry whitespace or '%'");
  bad([](SlurmOptions& o) { o.manifest = "/x%j.json"; }, "--manifest '/x%j.json'");
  bad([](SlurmOptions& o) { o.partition = "cpu\n#SBATCH --x"; }, "--partition");
  bad([](SlurmOptions& o) { o.time = "two hours"; }, "--time 'two hours': expected a SLURM time limit");
  for (const char* t : {"30", "30:00", "2:00:00", "1-0", "1-12:00", "1-12:00:00", "UNLIMITED"}) {
    SlurmOptions o = options();
    o.time = t;
    EXPECT_NO_THROW(validate(o)) << t;
  }
}

TEST(Slurm, WritesExecutableScriptsAndTheLogsFolder) {
  const test::TempDir tmp;
  const std::string dir = tmp.str();
  SlurmOptions o = options();
  o.out = std::filesystem::absolute(dir).string();
  write_slurm_scripts(o);
  namespace fs = std::filesystem;
  EXPECT_TRUE(fs::is_directory(dir + "/slurm/logs"));
  for (const char* f : {"/slurm/sweep.sbatch", "/slurm/report.sbatch"}) {
    ASSERT_TRUE(fs::exists(dir + f)) << f;
    EXPECT_NE(fs::status(dir + f).permissions() & fs::perms::owner_exec, fs::perms::none) << f;
  }
  EXPECT_EQ(test::read_file(dir + "/slurm/sweep.sbatch"), slurm_sweep_script(o));
}


}  // namespace
}  // namespace rfeps::batch
