#include "solver/ceres_path.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/check.h"
#include "core/disk.h"
#include "core/parallel.h"
#include "solver/interrupt.h"
#include "solver/initial.h"
#include "solver/regularization.h"

namespace dm {
namespace {

// Row-major dense kernel value at (dy, dx), 0 outside.
struct DenseKernel {
  int extent = 0;
  std::vector<float> weights;
  explicit DenseKernel(double r) {
    const DiskKernel k = DiskKernel::Make(r);
    extent = k.extent;
    weights = k.Dense();
  }
  float at(int dy, int dx) const { return weights[(dy + extent) * (2 * extent + 1) + dx + extent]; }
};

// The residual of one sensor at one pixel: C rows w (P + (1 - A) Bg - I),
// with A = sum h_j alpha_j, P = sum h_j alpha_j F_j, Bg = sum g_j B_j over the
// parameter blocks j plus the constant contribution of pixels without one.
class DataCost final : public ceres::CostFunction {
 public:
  DataCost(int channels, double weight, std::vector<double> h, std::vector<double> g, double a0,
           std::vector<double> p0, std::vector<double> bg0, std::vector<double> image)
      : C_(channels), w_(weight), h_(std::move(h)), g_(std::move(g)), a0_(a0), p0_(std::move(p0)),
        bg0_(std::move(bg0)), image_(std::move(image)) {
    set_num_residuals(C_);
    for (size_t j = 0; j < h_.size(); ++j) mutable_parameter_block_sizes()->push_back(1 + 2 * C_);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int K = 1 + 2 * C_;
    double A = a0_;
    double P[16], Bg[16];
    for (int c = 0; c < C_; ++c) {
      P[c] = p0_[c];
      Bg[c] = bg0_[c];
    }
    for (size_t j = 0; j < h_.size(); ++j) {
      const double* b = x[j];
      A += h_[j] * b[0];
      for (int c = 0; c < C_; ++c) {
        P[c] += h_[j] * b[0] * b[1 + c];
        Bg[c] += g_[j] * b[1 + C_ + c];
      }
    }
    for (int c = 0; c < C_; ++c) residuals[c] = w_ * (P[c] + (1.0 - A) * Bg[c] - image_[c]);
    if (jacobians == nullptr) return true;
    for (size_t j = 0; j < h_.size(); ++j) {
      double* J = jacobians[j];
      if (J == nullptr) continue;
      const double* b = x[j];
      std::fill(J, J + C_ * K, 0.0);
      for (int c = 0; c < C_; ++c) {
        J[c * K + 0] = w_ * h_[j] * (b[1 + c] - Bg[c]);
        J[c * K + 1 + c] = w_ * h_[j] * b[0];
        J[c * K + 1 + C_ + c] = w_ * g_[j] * (1.0 - A);
      }
    }
    return true;
  }

 private:
  int C_;
  double w_;
  std::vector<double> h_, g_;
  double a0_;
  std::vector<double> p0_, bg0_, image_;
};

// w (u_b - u_a - target) over entries of one or two blocks (a constant stands
// in for an entry without a block).
class PairCost final : public ceres::CostFunction {
 public:
  PairCost(double weight, double target, int block_size, int ka, int kb, bool a_is_block, bool b_is_block,
           double a_const, double b_const)
      : w_(weight), t_(target), ka_(ka), kb_(kb), a_block_(a_is_block), b_block_(b_is_block),
        a_const_(a_const), b_const_(b_const), K_(block_size) {
    set_num_residuals(1);
    if (a_block_) mutable_parameter_block_sizes()->push_back(K_);
    if (b_block_) mutable_parameter_block_sizes()->push_back(K_);
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    int next = 0;
    const double* pa = a_block_ ? x[next++] : nullptr;
    const double* pb = b_block_ ? x[next++] : nullptr;
    const double ua = pa ? pa[ka_] : a_const_, ub = pb ? pb[kb_] : b_const_;
    r[0] = w_ * (ub - ua - t_);
    if (J == nullptr) return true;
    next = 0;
    if (a_block_) {
      if (J[next]) {
        std::fill(J[next], J[next] + K_, 0.0);
        J[next][ka_] = -w_;
      }
      ++next;
    }
    if (b_block_ && J[next]) {
      std::fill(J[next], J[next] + K_, 0.0);
      J[next][kb_] = w_;
    }
    return true;
  }

 private:
  double w_, t_;
  int ka_, kb_;
  bool a_block_, b_block_;
  double a_const_, b_const_;
  int K_;
};

// w (u - u^2) on one entry of one block (discrimination).
class DiscriminationCost final : public ceres::CostFunction {
 public:
  DiscriminationCost(double weight, int block_size, int k) : w_(weight), k_(k), K_(block_size) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(K_);
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const double u = x[0][k_];
    r[0] = w_ * (u - u * u);
    if (J && J[0]) {
      std::fill(J[0], J[0] + K_, 0.0);
      J[0][k_] = w_ * (1.0 - 2.0 * u);
    }
    return true;
  }

 private:
  double w_;
  int k_, K_;
};

// pixel and block entry of an index into u
void Locate(const UnknownLayout& L, size_t index, size_t* pixel, int* k) {
  const size_t n = L.pixels(), C = L.channels;
  if (index < n) {
    *pixel = index;
    *k = 0;
  } else if (index < n * (1 + C)) {
    *pixel = (index - n) / C;
    *k = 1 + static_cast<int>((index - n) % C);
  } else {
    *pixel = (index - n * (1 + C)) / C;
    *k = 1 + static_cast<int>(C + (index - n * (1 + C)) % C);
  }
}

}  // namespace

CeresMattingProblem::CeresMattingProblem(const MattingInput& in, const SolveOptions& options,
                                         const Unknowns& u)
    : layout_(u.layout) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  AddParameterBlocks(u);
  AddDataRows(in, u);
  AddRegularizationRows(in, options, u);
}

// One block of the 1 + 2C values per pixel with a free entry, bounded to [0, 1]; its fixed entries held by a
// SubsetManifold.
void CeresMattingProblem::AddParameterBlocks(const Unknowns& u) {
  const int K = layout_.block_size();
  const size_t n = layout_.pixels();
  block_of_pixel_.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    bool any = false;
    for (int k = 0; k < K; ++k) any = any || u.free[layout_.block_var(i, k)];
    if (!any) continue;
    block_of_pixel_[i] = static_cast<int>(blocks_.size());
    std::vector<double> block(K);
    for (int k = 0; k < K; ++k) block[k] = u.values[layout_.block_var(i, k)];
    blocks_.push_back(std::move(block));
  }
  for (size_t i = 0; i < n; ++i) {
    const int b = block_of_pixel_[i];
    if (b < 0) continue;
    double* p = blocks_[b].data();
    problem_->AddParameterBlock(p, K);
    std::vector<int> fixed;
    for (int k = 0; k < K; ++k) {
      if (u.free[layout_.block_var(i, k)]) {
        problem_->SetParameterLowerBound(p, k, 0.0);
        problem_->SetParameterUpperBound(p, k, 1.0);
      } else {
        fixed.push_back(k);
      }
    }
    if (!fixed.empty()) problem_->SetManifold(p, new ceres::SubsetManifold(K, fixed));
  }

}

// Data rows: one residual block (C rows) per sensor pixel that a free block reaches, the fixed pixels folded
// into constants.
void CeresMattingProblem::AddDataRows(const MattingInput& in, const Unknowns& u) {
  const int H = in.height, W = in.width, C = in.channels;
  const float* alpha = u.alpha();
  const float* F = u.fg();
  const float* B = u.bg();
  for (size_t s = 0; s < in.rig.sensors.size(); ++s) {
    const Sensor& sensor = in.rig.sensors[s];
    const DenseKernel h(sensor.fg_radius), g(sensor.bg_radius);
    const int R = std::max(h.extent, g.extent);
    for (int y = 0; y < H; ++y) {
      ThrowIfInterrupted();
      for (int x = 0; x < W; ++x) {
        std::map<int, std::pair<double, double>> weights;  // pixel -> (h, g), edge-extended
        for (int dy = -R; dy <= R; ++dy)
          for (int dx = -R; dx <= R; ++dx) {
            const double hw = std::abs(dy) <= h.extent && std::abs(dx) <= h.extent ? h.at(dy, dx) : 0.0;
            const double gw = std::abs(dy) <= g.extent && std::abs(dx) <= g.extent ? g.at(dy, dx) : 0.0;
            if (hw == 0.0 && gw == 0.0) continue;
            const int j = std::clamp(y + dy, 0, H - 1) * W + std::clamp(x + dx, 0, W - 1);
            auto& e = weights[j];
            e.first += hw;
            e.second += gw;
          }
        std::vector<double> hb, gb, p0(C, 0.0), bg0(C, 0.0), image(C);
        std::vector<double*> params;
        double a0 = 0.0;
        for (const auto& [j, wts] : weights) {
          const int b = block_of_pixel_[j];
          if (b >= 0) {
            params.push_back(blocks_[b].data());
            hb.push_back(wts.first);
            gb.push_back(wts.second);
          } else {
            a0 += wts.first * alpha[j];
            for (int c = 0; c < C; ++c) {
              p0[c] += wts.first * alpha[j] * F[j * C + c];
              bg0[c] += wts.second * B[j * C + c];
            }
          }
        }
        if (params.empty()) continue;
        const size_t i = static_cast<size_t>(y) * W + x;
        for (int c = 0; c < C; ++c) image[c] = in.images[s][i * C + c];
        auto* cost = new DataCost(C, sensor.weight, hb, gb, a0, p0, bg0, image);
        problem_->AddResidualBlock(cost, nullptr, params);
        data_blocks_.push_back(params);
        data_costs_.push_back(cost);
      }
    }
  }

}

void CeresMattingProblem::AddRegularizationRows(const MattingInput& in, const SolveOptions& options,
                                                const Unknowns& u) {
  const int K = layout_.block_size();
  // Regularisation rows, the same rows as the matrix-free path.
  const SensorRoles roles = FindRoles(in.rig);
  const float* pinhole = in.images[roles.pinhole >= 0 ? roles.pinhole : 0];
  std::vector<float> target;
  if (options.regularization.background_frequency > 0)
    target = BackgroundFrequencyTarget(in, roles, ResolveThreads(options.num_threads));
  Regularization reg;
  reg.Build(u, pinhole, target.empty() ? nullptr : target.data(), options.regularization, 1);
  for (const auto& row : reg.pairs()) {
    size_t pa, pb;
    int ka, kb;
    Locate(layout_, row.a, &pa, &ka);
    Locate(layout_, row.b, &pb, &kb);
    const int ba = block_of_pixel_[pa], bb = block_of_pixel_[pb];
    std::vector<double*> params;
    if (ba >= 0) params.push_back(blocks_[ba].data());
    if (bb >= 0) params.push_back(blocks_[bb].data());
    if (params.empty()) continue;
    problem_->AddResidualBlock(new PairCost(row.weight, row.target, K, ka, kb, ba >= 0, bb >= 0,
                                            u.values[row.a], u.values[row.b]), nullptr, params);
  }
  for (const auto& row : reg.singles()) {
    size_t p;
    int k;
    Locate(layout_, row.a, &p, &k);
    problem_->AddResidualBlock(new DiscriminationCost(row.weight, K, k), nullptr,
                               blocks_[block_of_pixel_[p]].data());
  }
}

CeresMattingProblem::~CeresMattingProblem() = default;

void CeresMattingProblem::Extract(Unknowns* u) const {
  const int K = layout_.block_size();
  for (size_t i = 0; i < layout_.pixels(); ++i) {
    const int b = block_of_pixel_[i];
    if (b < 0) continue;
    for (int k = 0; k < K; ++k) {
      const size_t idx = layout_.block_var(i, k);
      if (u->free[idx]) u->values[idx] = static_cast<float>(std::clamp(blocks_[b][k], 0.0, 1.0));
    }
  }
}

double EstimatedJacobianBytes(const MattingInput& in, const Unknowns& u) {
  size_t free_pixels = 0;
  const UnknownLayout& L = u.layout;
  for (size_t i = 0; i < L.pixels(); ++i) {
    bool any = false;
    for (int k = 0; k < L.block_size(); ++k) any = any || u.free[L.block_var(i, k)];
    free_pixels += any;
  }
  double per_pixel = 0.0;  // Jacobian doubles contributed by one free pixel, all sensors
  for (const Sensor& s : in.rig.sensors) {
    const double rh = s.fg_radius < 0.5 ? 0.0 : s.fg_radius + 0.5;
    const double rg = s.bg_radius < 0.5 ? 0.0 : s.bg_radius + 0.5;
    const double support = 3.14159265 * std::max(rh, rg) * std::max(rh, rg) + 1.0;
    per_pixel += support * in.channels * L.block_size();
  }
  return free_pixels * per_pixel * sizeof(double) * 2.0;  // values + the CRS copy Ceres keeps
}

namespace {

// Ends the Ceres solve at the next iteration once a stop is requested.
class InterruptCallback final : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (!InterruptRequested()) return ceres::SOLVER_CONTINUE;
    interrupted = true;
    return ceres::SOLVER_ABORT;
  }
  bool interrupted = false;
};

ceres::Solver::Options CeresOptions(const SolveOptions& options) {
  DM_CHECK(options.regularization.matting_laplacian == 0,
           "the matting Laplacian prior is only on the matrix-free path");
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = options.ceres_dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  if (options.ceres_linear_solver == "sparse_normal_cholesky") {
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  } else if (options.ceres_linear_solver == "cgnr") {
    o.linear_solver_type = ceres::CGNR;
    o.preconditioner_type = ceres::JACOBI;  // the 7x7 block of each pixel
  } else {
    DM_CHECK(false, "ceres_linear_solver must be 'cgnr' or 'sparse_normal_cholesky', got '"
                        << options.ceres_linear_solver << "'");
  }
  o.max_num_iterations = options.max_iterations;
  o.max_linear_solver_iterations = options.max_cg_iterations;
  o.function_tolerance = options.function_tolerance;
  o.parameter_tolerance = std::max(options.step_tolerance, 1e-12);
  o.num_threads = ResolveThreads(options.num_threads);
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  std::string why;
  DM_CHECK(o.IsValid(&why), "invalid Ceres options: " << why
                                << (options.ceres_dogleg ? " (dogleg needs sparse_normal_cholesky)" : ""));
  return o;
}

}  // namespace

void MinimizeLevelCeres(const MattingInput& input, const SolveOptions& options, Unknowns* u,
                        SolveSummary* summary) {
  ceres::Solver::Options solver_options = CeresOptions(options);  // checked before building
  CeresMattingProblem problem(input, options, *u);
  InterruptCallback interrupt;
  solver_options.callbacks.push_back(&interrupt);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem.problem(), &ceres_summary);
  if (interrupt.interrupted) throw Interrupted();
  problem.Extract(u);
  summary->iterations += static_cast<int>(ceres_summary.iterations.size());
  for (const auto& it : ceres_summary.iterations) {
    summary->cg_iterations += it.linear_solver_iterations;
    if (it.step_is_successful) summary->cost_history.push_back(it.cost);
  }
  std::string reason = ceres::TerminationTypeToString(ceres_summary.termination_type);
  std::transform(reason.begin(), reason.end(), reason.begin(), ::tolower);
  summary->termination = "ceres_" + reason + ": " + ceres_summary.message;
}

double CeresCostAndGradient(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                            std::vector<double>* gradient) {
  CeresMattingProblem problem(input, options, u);
  double cost = 0.0;
  std::vector<double> g;
  ceres::Problem::EvaluateOptions eval;
  eval.apply_loss_function = false;
  std::vector<double*> blocks;
  problem.problem().GetParameterBlocks(&blocks);
  // Evaluate in the ambient space (the manifold would project fixed entries away).
  for (double* b : blocks) problem.problem().SetManifold(b, nullptr);
  eval.parameter_blocks = blocks;
  problem.problem().Evaluate(eval, &cost, nullptr, &g, nullptr);
  const UnknownLayout& L = u.layout;
  const int K = L.block_size();
  gradient->assign(L.size(), 0.0);
  std::map<const double*, size_t> offset;  // where each block's entries sit in g
  for (size_t k = 0; k < blocks.size(); ++k) offset[blocks[k]] = k * K;
  for (size_t i = 0; i < L.pixels(); ++i) {
    const double* b = problem.block_of_pixel(i);
    if (b == nullptr) continue;
    const size_t base = offset.at(b);
    for (int k = 0; k < K; ++k)
      if (u.free[L.block_var(i, k)]) (*gradient)[L.block_var(i, k)] = g[base + k];
  }
  return cost;
}

double CheckCeresJacobians(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                           int max_blocks) {
  CeresMattingProblem problem(input, options, u);
  ceres::NumericDiffOptions numeric;
  double worst = 0.0;
  const size_t count = problem.num_data_blocks();
  const size_t step = std::max<size_t>(1, count / std::max(1, max_blocks));
  for (size_t k = 0; k < count; k += step) {
    const auto& params = problem.data_block_parameters(k);
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;  // ambient space
    ceres::GradientChecker checker(problem.data_cost(k), no_manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    checker.Probe(params.data(), 1e-6, &results);
    worst = std::max(worst, results.maximum_relative_error);
  }
  return worst;
}

}  // namespace dm
