#include "wall/tying_condensation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace capsule::wall
{
namespace
{
/// Copy of the AIJ matrix @p A (sequential or distributed) without its entries of
/// magnitude <= tol * max|A| (the structurally present, numerically zero entries).
Mat filtered_copy(Mat A, double tol)
{
  PetscInt m, n, r0, r1, c0, c1;
  MatGetLocalSize(A, &m, &n);
  MatGetOwnershipRange(A, &r0, &r1);
  MatGetOwnershipRangeColumn(A, &c0, &c1);
  double amax = 0;
  MatNorm(A, NORM_MAX, &amax);
  const double cut = tol * amax;
  std::vector<PetscInt> d_nnz(m, 0), o_nnz(m, 0);
  for (PetscInt i = r0; i < r1; ++i)
  {
    PetscInt nc;
    const PetscInt* c;
    const PetscScalar* v;
    MatGetRow(A, i, &nc, &c, &v);
    for (PetscInt k = 0; k < nc; ++k)
      if (std::abs(v[k]) > cut)
        ++(c[k] >= c0 && c[k] < c1 ? d_nnz : o_nnz)[i - r0];
    MatRestoreRow(A, i, &nc, &c, &v);
  }
  MPI_Comm comm;
  PetscObjectGetComm(reinterpret_cast<PetscObject>(A), &comm);
  Mat B;
  MatCreateAIJ(comm, m, n, PETSC_DETERMINE, PETSC_DETERMINE, 0, d_nnz.data(), 0, o_nnz.data(),
               &B);
  std::vector<PetscInt> cols;
  std::vector<PetscScalar> vals;
  for (PetscInt i = r0; i < r1; ++i)
  {
    PetscInt nc;
    const PetscInt* c;
    const PetscScalar* v;
    MatGetRow(A, i, &nc, &c, &v);
    cols.clear(), vals.clear();
    for (PetscInt k = 0; k < nc; ++k)
      if (std::abs(v[k]) > cut)
        cols.push_back(c[k]), vals.push_back(v[k]);
    MatRestoreRow(A, i, &nc, &c, &v);
    MatSetValues(B, 1, &i, static_cast<PetscInt>(cols.size()), cols.data(), vals.data(),
                 INSERT_VALUES);
  }
  MatAssemblyBegin(B, MAT_FINAL_ASSEMBLY);
  MatAssemblyEnd(B, MAT_FINAL_ASSEMBLY);
  return B;
}

Mat submatrix(Mat J, IS rows, IS cols)
{
  Mat B;
  MatCreateSubMatrix(J, rows, cols, MAT_INITIAL_MATRIX, &B);
  return B;
}

constexpr double zero_tol = 1e-13;
} // namespace

TyingCondensation::TyingCondensation(std::vector<PetscInt> t, std::vector<PetscInt> g,
                                     std::vector<PetscInt> p)
    : TyingCondensation(PETSC_COMM_SELF, std::move(t), std::move(g), std::move(p), 0)
{
}

TyingCondensation::TyingCondensation(MPI_Comm comm, std::vector<PetscInt> t,
                                     std::vector<PetscInt> g, std::vector<PetscInt> p,
                                     PetscInt offset)
    : _comm(comm), _t(std::move(t)), _g(std::move(g)), _p(std::move(p))
{
  if (_g.size() != _p.size())
    throw std::invalid_argument("TyingCondensation: one multiplier per tied strain expected");
  auto local = [offset](const std::vector<PetscInt>& idx)
  {
    std::vector<PetscInt> l(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      l[k] = idx[k] - offset;
    return l;
  };
  _tl = local(_t), _gl = local(_g), _pl = local(_p);
  auto make_is = [comm](const std::vector<PetscInt>& idx, IS* is)
  {
    ISCreateGeneral(comm, static_cast<PetscInt>(idx.size()), idx.data(), PETSC_COPY_VALUES, is);
  };
  make_is(_t, &_ist);
  make_is(_g, &_isg);
  make_is(_p, &_isp);
  auto make_vec = [comm](std::size_t n, Vec* v)
  {
    VecCreate(comm, v);
    VecSetSizes(*v, static_cast<PetscInt>(n), PETSC_DETERMINE);
    VecSetType(*v, VECSTANDARD);
  };
  make_vec(_t.size(), &_rt);
  VecDuplicate(_rt, &_dt);
  make_vec(_g.size(), &_wg);
  VecDuplicate(_wg, &_wg2);
  PC pc;
  KSPCreate(comm, &_ksp);
  KSPSetType(_ksp, KSPPREONLY);
  KSPGetPC(_ksp, &pc);
  PCSetType(pc, PCCHOLESKY);
  PCFactorSetMatSolverType(pc, MATSOLVERMUMPS);
  KSPSetOptionsPrefix(_ksp, "shell_condensed_");
  // On more than one rank MUMPS factors a large root front with ScaLAPACK, which does not
  // count its negative pivots: INFOG(12), the saddle check, is then incomplete. ICNTL(13)
  // = 1 keeps the root on one rank (PETSc's MatGetInertia for MUMPS demands the same).
  int size = 1;
  MPI_Comm_size(comm, &size);
  PetscBool set = PETSC_FALSE;
  PetscOptionsHasName(nullptr, nullptr, "-shell_condensed_mat_mumps_icntl_13", &set);
  if (size > 1 && !set)
    PetscOptionsSetValue(nullptr, "-shell_condensed_mat_mumps_icntl_13", "1");
  KSPSetFromOptions(_ksp);
}

void TyingCondensation::release()
{
  for (Mat* M : {&_C, &_A, &_S})
    if (*M)
      MatDestroy(M);
}

TyingCondensation::~TyingCondensation()
{
  release();
  KSPDestroy(&_ksp);
  for (IS* is : {&_ist, &_isg, &_isp})
    ISDestroy(is);
  for (Vec* v : {&_rt, &_dt, &_wg, &_wg2})
    VecDestroy(v);
}

void TyingCondensation::factor(Mat J)
{
  release();
  double jmax = 0;
  MatNorm(J, NORM_MAX, &jmax);

  // The blocks that must vanish.
  for (auto [rows, cols, what] : {std::tuple<IS, IS, const char*>{_ist, _isg, "rotation-strain"},
                                  std::tuple<IS, IS, const char*>{_isp, _isp, "multiplier-multiplier"}})
  {
    Mat B = submatrix(J, rows, cols);
    double bmax = 0;
    MatNorm(B, NORM_MAX, &bmax);
    MatDestroy(&B);
    if (bmax > 1e-10 * jmax)
      throw std::runtime_error(std::string("TyingCondensation: the ") + what
                               + " block of the shell's Newton matrix is not zero");
  }
  // D: diagonal multiplier-strain coupling (g[k] and p[k] on the same edge).
  {
    Mat D = submatrix(J, _isp, _isg);
    Vec dv;
    MatCreateVecs(D, nullptr, &dv);
    MatGetDiagonal(D, dv);
    double dnorm = 0, offmax = 0;
    MatNorm(D, NORM_MAX, &dnorm);
    const PetscScalar* a;
    VecGetArrayRead(dv, &a);
    _dinv.resize(_g.size());
    double dmin = INFINITY;
    for (std::size_t k = 0; k < _g.size(); ++k)
      dmin = std::min(dmin, std::abs(a[k])), _dinv[k] = 1.0 / a[k];
    VecRestoreArrayRead(dv, &a);
    // Off-diagonal part: D minus its diagonal.
    Vec neg;
    VecDuplicate(dv, &neg);
    VecCopy(dv, neg);
    VecScale(neg, -1.0);
    MatDiagonalSet(D, neg, ADD_VALUES);
    MatNorm(D, NORM_MAX, &offmax);
    VecDestroy(&neg);
    VecDestroy(&dv);
    MatDestroy(&D);
    MPI_Allreduce(MPI_IN_PLACE, &dmin, 1, MPI_DOUBLE, MPI_MIN, _comm); // every rank throws or none
    if (!(dmin > 1e-12 * dnorm) || offmax > 1e-10 * dnorm)
      throw std::runtime_error("TyingCondensation: the multiplier-strain block of the "
                               "shell's Newton matrix is not an invertible diagonal");
  }
  Mat Jf = filtered_copy(J, zero_tol);
  Mat K = submatrix(Jf, _ist, _ist);
  _C = submatrix(Jf, _isp, _ist);
  _A = submatrix(Jf, _isg, _isg);
  MatDestroy(&Jf);

  // S = K + C^T (D^-1 A D^-1) C
  Mat As, CtAC;
  MatDuplicate(_A, MAT_COPY_VALUES, &As);
  Vec dinv;
  VecCreateMPIWithArray(_comm, 1, static_cast<PetscInt>(_dinv.size()), PETSC_DETERMINE,
                        _dinv.data(), &dinv);
  MatDiagonalScale(As, dinv, dinv);
  VecDestroy(&dinv);
  MatPtAP(As, _C, MAT_INITIAL_MATRIX, 2.0, &CtAC);
  MatDestroy(&As);
  MatAXPY(CtAC, 1.0, K, DIFFERENT_NONZERO_PATTERN);
  MatDestroy(&K);
  _S = CtAC;
  MatSetOption(_S, MAT_SYMMETRIC, PETSC_TRUE);
  MatInfo info;
  MatGetInfo(_S, MAT_LOCAL, &info);
  _s_nnz = info.nz_used;
  KSPSetOperators(_ksp, _S, _S);
  KSPSetUp(_ksp);
  PC pc;
  Mat F;
  KSPGetPC(_ksp, &pc);
  PCFactorGetMatrix(pc, &F);
  PetscInt neg = 0;
  MatMumpsGetInfog(F, 12, &neg);
  _negative_pivots = static_cast<int>(neg);
}

void TyingCondensation::solve(Vec r, Vec d)
{
  if (!_S)
    throw std::logic_error("TyingCondensation::solve before factor");
  const PetscScalar* ra;
  VecGetArrayRead(r, &ra);
  const std::size_t m = _g.size(), n = _t.size();
  // rt = r_t - C^T (D^-1 r_g) + C^T (D^-1 A D^-1 r_p)
  {
    PetscScalar *wg, *wg2, *rt;
    VecGetArray(_wg, &wg);
    for (std::size_t k = 0; k < m; ++k)
      wg[k] = _dinv[k] * ra[_pl[k]]; // D^-1 r_p
    VecRestoreArray(_wg, &wg);
    MatMult(_A, _wg, _wg2); // A D^-1 r_p
    VecGetArray(_wg2, &wg2);
    for (std::size_t k = 0; k < m; ++k)
      wg2[k] = _dinv[k] * (wg2[k] - ra[_gl[k]]);
    VecRestoreArray(_wg2, &wg2);
    MatMultTranspose(_C, _wg2, _rt);
    VecGetArray(_rt, &rt);
    for (std::size_t k = 0; k < n; ++k)
      rt[k] += ra[_tl[k]];
    VecRestoreArray(_rt, &rt);
  }
  KSPSolve(_ksp, _rt, _dt);
  PetscScalar* da;
  VecGetArray(d, &da);
  {
    const PetscScalar* dt;
    VecGetArrayRead(_dt, &dt);
    for (std::size_t k = 0; k < n; ++k)
      da[_tl[k]] = dt[k];
    VecRestoreArrayRead(_dt, &dt);
  }
  // g = D^-1 (r_p - C t); p = D^-1 (r_g - A g)
  MatMult(_C, _dt, _wg);
  PetscScalar* wg;
  VecGetArray(_wg, &wg);
  for (std::size_t k = 0; k < m; ++k)
  {
    wg[k] = _dinv[k] * (ra[_pl[k]] - wg[k]);
    da[_gl[k]] = wg[k];
  }
  VecRestoreArray(_wg, &wg);
  MatMult(_A, _wg, _wg2);
  const PetscScalar* ag;
  VecGetArrayRead(_wg2, &ag);
  for (std::size_t k = 0; k < m; ++k)
    da[_pl[k]] = _dinv[k] * (ra[_gl[k]] - ag[k]);
  VecRestoreArrayRead(_wg2, &ag);
  VecRestoreArray(d, &da);
  VecRestoreArrayRead(r, &ra);
}

} // namespace capsule::wall
