// Pinocchio's side of run.sh: RNEA, CRBA, ABA (forward dynamics with the URDF's viscous
// damping applied as tau - D dq, as this project's model (1) has it) and one RK4 step of 25 us
// on ABA, timed by the method of examples/compare_calls.rs (64 states from the same linear
// congruential sequence, 200 000 calls cycling through them, best of three passes), printed
// as JSON lines.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

using Eigen::VectorXd;

static const int REPS = 200000;
static const int STATES = 64;

template <class F> double time_ns(F f) {
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < REPS; ++k) f(k % STATES);
    double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / REPS;
    if (ns < best) best = ns;
  }
  return best;
}

static void emit(const char* call, double ns) {
  std::printf("{\"lib\": \"pinocchio\", \"call\": \"%s\", \"ns\": %.1f}\n", call, ns);
}

int main(int argc, char** argv) {
  if (argc < 2) { std::fprintf(stderr, "usage: pinocchio_calls URDF\n"); return 2; }
  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model);
  model.gravity.linear() << 0.0, 0.0, -9.81;
  if (model.nq != model.nv) {
    // The states below are drawn as n angles; a continuous joint is (cos, sin) in Pinocchio.
    std::fprintf(stderr, "pinocchio_calls: %s has joints with nq != nv (continuous or floating: nq %d, nv %d); only revolute and prismatic joints are timed\n",
                 argv[1], int(model.nq), int(model.nv));
    return 3;
  }
  pinocchio::Data data(model);
  const int n = model.nv;
  uint64_t x = 12345;
  auto next = [&]() {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(x >> 11) / double(1ULL << 53) * 2.0 - 1.0;
  };
  std::vector<VectorXd> qs, dqs, taus;
  for (int s = 0; s < STATES; ++s) {
    VectorXd q(n), dq(n), tau(n);
    for (int i = 0; i < n; ++i) q[i] = next();
    for (int i = 0; i < n; ++i) dq[i] = next();
    for (int i = 0; i < n; ++i) tau[i] = 5.0 * next();
    qs.push_back(q); dqs.push_back(dq); taus.push_back(tau);
  }
  const VectorXd zeros = VectorXd::Zero(n);
  const VectorXd damping = model.damping;
  double sum = 0.0;
  emit("rnea", time_ns([&](int k) { sum += pinocchio::rnea(model, data, qs[k], dqs[k], zeros)[0]; }));
  emit("crba", time_ns([&](int k) { sum += pinocchio::crba(model, data, qs[k])(0, 0); }));
  VectorXd rhs(n);
  emit("forward_dynamics", time_ns([&](int k) {
    rhs = taus[k] - damping.cwiseProduct(dqs[k]);
    sum += pinocchio::aba(model, data, qs[k], dqs[k], rhs)[0];
  }));
  // One classical RK4 step of h = 25 us, the torque held, four ABA evaluations.
  const double h = 25e-6;
  VectorXd q(n), dq(n), qs_(n), dqs_(n), kq[4], kdq[4];
  for (int s = 0; s < 4; ++s) { kq[s].resize(n); kdq[s].resize(n); }
  emit("rk4_step_25us", time_ns([&](int k) {
    q = qs[k]; dq = dqs[k];
    const double a[4] = {0.0, 0.5, 0.5, 1.0};
    for (int s = 0; s < 4; ++s) {
      if (s == 0) { qs_ = q; dqs_ = dq; }
      else { qs_ = q + a[s] * h * kq[s - 1]; dqs_ = dq + a[s] * h * kdq[s - 1]; }
      rhs = taus[k] - damping.cwiseProduct(dqs_);
      kdq[s] = pinocchio::aba(model, data, qs_, dqs_, rhs);
      kq[s] = dqs_;
    }
    q += h / 6.0 * (kq[0] + 2.0 * kq[1] + 2.0 * kq[2] + kq[3]);
    dq += h / 6.0 * (kdq[0] + 2.0 * kdq[1] + 2.0 * kdq[2] + kdq[3]);
    sum += q[0];
  }));
  std::fprintf(stderr, "checksum %e\n", sum);
  return 0;
}
