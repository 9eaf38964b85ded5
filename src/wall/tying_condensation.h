// Static condensation of the MITC3 tying fields out of the shell's Newton system.
#pragma once

#include <petscksp.h>
#include <petscmat.h>

#include <vector>

namespace capsule::wall
{

/// With one tying point per edge (MITC3) the Newton matrix of the wall, ordered
/// (rotations t, tied shear strains g, multipliers p), is
///   [K  0  C^T]
///   [0  A  D  ]   D diagonal (edge e's tying involves only g_e), A the N1curl
///   [C  D  0  ]   "mass" of the shear energy,
/// so g = D^-1 (r_p - C t) and p = D^-1 (r_g - A g) are eliminated exactly, leaving the
/// symmetric rotation system S t = r_t - C^T D^-1 r_g + C^T D^-1 A D^-1 r_p with
/// S = K + C^T D^-1 A D^-1 C: two unknowns per node instead of two plus two per edge,
/// and no zero diagonal block. S is factored by MUMPS (LDL^T). Exact zeros of the
/// assembled pattern (interior-facet terms that touch one side only) are dropped.
class TyingCondensation
{
public:
  /// @param t  indices of the rotation unknowns in the system
  /// @param g  indices of the tied strain unknowns, one per edge
  /// @param p  indices of the multipliers, p[k] on the same edge as g[k]
  TyingCondensation(std::vector<PetscInt> t, std::vector<PetscInt> g, std::vector<PetscInt> p);
  /// Distributed over @p comm (collective): @p t, @p g, @p p are the global indices of
  /// the unknowns this rank owns (its rows of the system), and a system vector's local
  /// entry k is its global index @p offset + k.
  TyingCondensation(MPI_Comm comm, std::vector<PetscInt> t, std::vector<PetscInt> g,
                    std::vector<PetscInt> p, PetscInt offset);
  ~TyingCondensation();
  TyingCondensation(const TyingCondensation&) = delete;
  TyingCondensation& operator=(const TyingCondensation&) = delete;

  /// Condense and factor the Newton matrix @p J (AIJ on the constructor's communicator). Throws if J does not
  /// have the block structure above (a nonzero t-g or p-p block, a zero in D).
  void factor(Mat J);

  /// Solve J d = r with the last factorization (d, r: full system vectors).
  void solve(Vec r, Vec d);

  /// Number of rotation unknowns on this rank and the nonzeros of S on this rank (after
  /// the last factor()).
  PetscInt rotation_unknowns() const { return static_cast<PetscInt>(_t.size()); }
  double s_nonzeros() const { return _s_nnz; }

  /// Negative pivots of the LDL^T factorization of S (MUMPS INFOG(12)) at the last
  /// factor(): by Sylvester's law the number of negative eigenvalues of S, i.e. of the
  /// wall's director Hessian on the tying constraints. Nonzero means the director
  /// field at which S was formed is a saddle of the energy, not a minimum.
  int negative_pivots() const { return _negative_pivots; }

  /// The condensed rotation matrix S of the last factor() (rotation unknowns in the
  /// order of the constructor's @p t), for diagnostics.
  Mat condensed_matrix() const { return _S; }

private:
  MPI_Comm _comm = PETSC_COMM_SELF;
  std::vector<PetscInt> _t, _g, _p; // global indices
  std::vector<PetscInt> _tl, _gl, _pl; // local indices into a system vector's array
  IS _ist = nullptr, _isg = nullptr, _isp = nullptr;
  Mat _C = nullptr, _A = nullptr, _S = nullptr;
  std::vector<double> _dinv;
  Vec _rt = nullptr, _wg = nullptr, _wg2 = nullptr, _dt = nullptr;
  KSP _ksp = nullptr;
  double _s_nnz = 0;
  int _negative_pivots = 0;
  void release();
};

} // namespace capsule::wall
