// Plain-Pinocchio speed baseline for aerovdc's generated kernels.
//
// For each URDF given on the command line: build a free-flyer model, draw 256
// random states, and time pinocchio::rnea, pinocchio::aba and pinocchio::crba.
// Each call runs REPS repetitions of ITERS calls (cycling through the states);
// reported are the best and the median repetition, as mean ns per call. One output entry of every call is
// summed into a volatile sink so the work cannot be dropped.
//
// Usage: bench [--iters N] [--reps R] [--seed S] URDF...
// Prints one JSON object per URDF on its own line.
//
// Build flags: see run.sh (do NOT use -march=native: the prebuilt parser
// library is generic x86-64 and mixing it with native code segfaults).

#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using pinocchio::Model;
using pinocchio::Data;
using Eigen::VectorXd;

static volatile double g_sink = 0.0;

static const int kStates = 256;  // power of two: index with a mask

struct States {
  std::vector<VectorXd> q, v, a, tau;
};

static std::string json_escape(const std::string &s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') { o += '\\'; o += c; }
    else if (static_cast<unsigned char>(c) < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
    else o += c;
  }
  return o;
}

static States make_states(Model &model, unsigned seed) {
  // randomConfiguration needs finite bounds. The free-flyer translation (and
  // any other unbounded coordinate) gets [-1, 1]; quaternions and
  // continuous-joint (cos, sin) pairs are drawn by the joints themselves and
  // normalised regardless of these bounds.
  VectorXd lo = model.lowerPositionLimit, hi = model.upperPositionLimit;
  for (int i = 0; i < model.nq; ++i) {
    if (!std::isfinite(lo[i]) || lo[i] < -1e10) lo[i] = -1.0;
    if (!std::isfinite(hi[i]) || hi[i] > 1e10) hi[i] = 1.0;
    if (hi[i] < lo[i]) std::swap(lo[i], hi[i]);
  }

  // Velocity indices of continuous joints (nq = 2, nv = 1: RevoluteUnbounded),
  // i.e. the rotors: they spin at hundreds of rad/s.
  std::vector<int> fast;
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
    const auto &jm = model.joints[j];
    if (jm.nq() == 2 && jm.nv() == 1) fast.push_back(jm.idx_v());
  }

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> rate(200.0, 900.0);
  std::srand(seed);  // Pinocchio's randomConfiguration draws from rand()

  States s;
  for (int k = 0; k < kStates; ++k) {
    VectorXd q = pinocchio::randomConfiguration(model, lo, hi);
    VectorXd v(model.nv), a(model.nv), tau(model.nv);
    for (int i = 0; i < model.nv; ++i) { v[i] = u(rng); a[i] = 2.0 * u(rng); tau[i] = 5.0 * u(rng); }
    for (int i : fast) {
      v[i] = (u(rng) < 0 ? -1.0 : 1.0) * rate(rng);
      a[i] = 50.0 * u(rng);
    }
    s.q.push_back(q); s.v.push_back(v); s.a.push_back(a); s.tau.push_back(tau);
  }
  return s;
}

struct Timing {
  double best, median;  // ns per call over one repetition of ITERS calls
};

template <class F>
static Timing time_ns(long iters, int reps, F &&f) {
  using clk = std::chrono::steady_clock;
  // Warm-up: touch every state and fault in the code and data.
  for (long i = 0; i < 4 * kStates; ++i) f(static_cast<int>(i & (kStates - 1)));
  std::vector<double> ns;
  long i = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = clk::now();
    for (long n = 0; n < iters; ++n, ++i) f(static_cast<int>(i & (kStates - 1)));
    auto t1 = clk::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(iters));
  }
  std::sort(ns.begin(), ns.end());
  return {ns.front(), ns[ns.size() / 2]};
}

int main(int argc, char **argv) {
  long iters = 1000000;
  int reps = 3;
  unsigned seed = 12345;
  std::vector<std::string> urdfs;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto need = [&](const char *name) -> const char * {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench: %s needs a value\n", name); std::exit(2); }
      return argv[++i];
    };
    if (a == "--iters") iters = std::atol(need("--iters"));
    else if (a == "--reps") reps = std::atoi(need("--reps"));
    else if (a == "--seed") seed = (unsigned)std::strtoul(need("--seed"), nullptr, 10);
    else if (a == "-h" || a == "--help") {
      std::printf("usage: bench [--iters N] [--reps R] [--seed S] URDF...\n");
      return 0;
    } else urdfs.push_back(a);
  }
  if (urdfs.empty() || iters <= 0 || reps <= 0) {
    std::fprintf(stderr, "usage: bench [--iters N] [--reps R] [--seed S] URDF...\n");
    return 2;
  }

  int status = 0;
  for (const auto &path : urdfs) {
    Model model;
    try {
      pinocchio::urdf::buildModel(path, pinocchio::JointModelFreeFlyer(), model);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "bench: cannot load %s: %s\n", path.c_str(), e.what());
      status = 1;
      continue;
    }
    Data data(model);
    g_sink = 0.0;
    States s = make_states(model, seed);

    Timing rnea = time_ns(iters, reps, [&](int k) {
      pinocchio::rnea(model, data, s.q[k], s.v[k], s.a[k]);
      g_sink = g_sink + data.tau[0];
    });
    Timing aba = time_ns(iters, reps, [&](int k) {
      pinocchio::aba(model, data, s.q[k], s.v[k], s.tau[k]);
      g_sink = g_sink + data.ddq[0];
    });
    Timing crba = time_ns(iters, reps, [&](int k) {
      pinocchio::crba(model, data, s.q[k]);
      g_sink = g_sink + data.M(0, 0);
    });

    if (!std::isfinite(g_sink)) {
      std::fprintf(stderr, "bench: non-finite result for %s\n", path.c_str());
      status = 1;
    }
    std::printf(
        "{\"urdf\": \"%s\", \"name\": \"%s\", \"nq\": %d, \"nv\": %d, \"njoints\": %d, "
        "\"rnea_ns\": %.1f, \"aba_ns\": %.1f, \"crba_ns\": %.1f, "
        "\"rnea_median_ns\": %.1f, \"aba_median_ns\": %.1f, \"crba_median_ns\": %.1f, "
        "\"iters\": %ld, \"reps\": %d, \"states\": %d}\n",
        json_escape(path).c_str(), json_escape(model.name).c_str(), model.nq, model.nv, model.njoints,
        rnea.best, aba.best, crba.best, rnea.median, aba.median, crba.median, iters, reps, kStates);
    std::fflush(stdout);
  }
  return status;
}
