// Pinocchio side of rcf's scaling benchmark: crba (LOCAL, the default), rnea and aba on the
// generated chains and four-legged trees (URDFs written by `cargo run --example scaling_urdfs`).
// Built and run by run.sh against the Pinocchio pip wheel; the methodology is that of
// shared/anchors/pinocchio_bench.cpp: 256 random but fixed inputs cycled one per call, REPEATS
// repeats of ITERS calls after a warm-up of ITERS/4, median (min, max) of the repeats in ns/call.
//
// Usage: pinocchio_scaling [--repeats R] [--iters N] NAME=FILE.urdf[:ff] ...
//   (":ff" = add a free-flyer root; the chains are fixed-base)
// Output, one line per (model, call): "NAME CALL median min max"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

using namespace pinocchio;

static int REPEATS = 15;
static int ITERS = 20000;
static const int N_CONF = 256;
static double checksum = 0.0;

template<class F>
static void bench(const std::string & model, const char * call, F && f)
{
  using clk = std::chrono::steady_clock;
  for (int i = 0; i < ITERS / 4; ++i)
    f(i % N_CONF);
  std::vector<double> ns;
  for (int r = 0; r < REPEATS; ++r)
  {
    auto t0 = clk::now();
    for (int i = 0; i < ITERS; ++i)
      f(i % N_CONF);
    auto t1 = clk::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / ITERS);
  }
  std::sort(ns.begin(), ns.end());
  const size_t h = ns.size() / 2;
  const double med = ns.size() % 2 ? ns[h] : 0.5 * (ns[h - 1] + ns[h]);
  std::printf("%s %s %.1f %.1f %.1f\n", model.c_str(), call, med, ns.front(), ns.back());
  std::fflush(stdout);
}

static void run(const std::string & name, const std::string & file, bool ff)
{
  Model model;
  if (ff)
    pinocchio::urdf::buildModel(file, JointModelFreeFlyer(), model);
  else
    pinocchio::urdf::buildModel(file, model);
  Data data(model);
  std::srand(12345);
  if (ff)
  {
    model.lowerPositionLimit.head<3>().setConstant(-1.0);
    model.upperPositionLimit.head<3>().setConstant(1.0);
  }
  std::vector<Eigen::VectorXd> Q, V, A, T;
  for (int i = 0; i < N_CONF; ++i)
  {
    Q.push_back(randomConfiguration(model));
    V.push_back(Eigen::VectorXd::Random(model.nv));
    A.push_back(Eigen::VectorXd::Random(model.nv));
    T.push_back(Eigen::VectorXd::Random(model.nv) * 50.0);
  }
  bench(name, "crba", [&](int i) {
    crba(model, data, Q[i], Convention::LOCAL);
    checksum += data.M(0, 0);
  });
  bench(name, "rnea", [&](int i) {
    rnea(model, data, Q[i], V[i], A[i]);
    checksum += data.tau[0];
  });
  bench(name, "aba", [&](int i) {
    aba(model, data, Q[i], V[i], T[i], Convention::LOCAL);
    checksum += data.ddq[0];
  });
}

int main(int argc, char ** argv)
{
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) REPEATS = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--iters") && i + 1 < argc) ITERS = std::atoi(argv[++i]);
    else
    {
      std::string arg = argv[i];
      const size_t eq = arg.find('=');
      if (eq == std::string::npos) { std::fprintf(stderr, "bad argument %s\n", argv[i]); return 2; }
      std::string file = arg.substr(eq + 1);
      bool ff = false;
      if (file.size() > 3 && file.compare(file.size() - 3, 3, ":ff") == 0) { ff = true; file.resize(file.size() - 3); }
      run(arg.substr(0, eq), file, ff);
    }
  }
  std::fprintf(stderr, "checksum %.6g\n", checksum);
  return 0;
}
