!----------------------------------------------------------------------
!   greenhill : Greenhill's clamped rod, for the AUTO-07p side of
!               benchmarks/bench_auto.py (rodbvp issue 12, item 5).
!
!   An inextensible Kirchhoff rod of length L (energy density
!   (kappa1^2 + chi2 kappa2^2 + chi3 kappa3^2)/2, scaled by the bending
!   stiffness k1), arclength s in [-L/2, L/2], AUTO's t = s/L + 1/2.
!   First end at the origin, clamped with the fixed frame; second end on
!   the z axis, clamped in the fixed frame turned by the angle TWIST about
!   z, free to slide along z under zero axial force.  This is
!   rodbvp.problems.straight_rod.greenhill("clamped", ...) with
!   chi2 = 1 + EPS (EPS = 0: the isotropic rod of rodbvp's default).
!
!   Classical first-order form, 13 states:
!     U(1:3)   m     the contact moment (intrinsic torque S), material components
!     U(4:6)   N     the contact force in the fixed frame (the force exerted
!                    by the part at larger s on the part at smaller s), constant
!     U(7:10)  q     unit quaternion of the material frame, e_i = R(q) E_i
!     U(11:13) r     centre line (X, Y, Z)
!   with kappa = K^-1 m, K = diag(1, chi2, chi3), n = R^T N and
!     m' = -kappa x m - e3 x n,   N' = 0,
!     q' = q (0, kappa) / 2,      r' = R(q) e3           (' = d/ds).
!
!   Parameters: PAR(1) TWIST (end rotation about z, the continuation
!   parameter), PAR(2) EPS (chi2 = 1 + EPS), PAR(3) CHI3, PAR(4) L.
!   Output only: PAR(5) ZEND = Z(L/2), PAR(6) M3START = the axial moment
!   m3(-L/2).
!----------------------------------------------------------------------

MODULE greenhill_rod
  IMPLICIT NONE
CONTAINS

  ! R(q) = (q0^2 - v.v) I + 2 v v^T + 2 q0 [v]x and its derivatives dR(:,:,k)
  ! with respect to q(k), k = 1..4 (q = (q0, v)).
  SUBROUTINE ROTATION(q, R, dR)
    DOUBLE PRECISION, INTENT(IN) :: q(4)
    DOUBLE PRECISION, INTENT(OUT) :: R(3,3), dR(3,3,4)
    DOUBLE PRECISION q0, q1, q2, q3
    q0 = q(1); q1 = q(2); q2 = q(3); q3 = q(4)
    R(1,:) = (/ q0*q0+q1*q1-q2*q2-q3*q3, 2*(q1*q2-q0*q3), 2*(q1*q3+q0*q2) /)
    R(2,:) = (/ 2*(q1*q2+q0*q3), q0*q0-q1*q1+q2*q2-q3*q3, 2*(q2*q3-q0*q1) /)
    R(3,:) = (/ 2*(q1*q3-q0*q2), 2*(q2*q3+q0*q1), q0*q0-q1*q1-q2*q2+q3*q3 /)
    dR(1,:,1) = 2*(/  q0, -q3,  q2 /)
    dR(2,:,1) = 2*(/  q3,  q0, -q1 /)
    dR(3,:,1) = 2*(/ -q2,  q1,  q0 /)
    dR(1,:,2) = 2*(/  q1,  q2,  q3 /)
    dR(2,:,2) = 2*(/  q2, -q1, -q0 /)
    dR(3,:,2) = 2*(/  q3,  q0, -q1 /)
    dR(1,:,3) = 2*(/ -q2,  q1,  q0 /)
    dR(2,:,3) = 2*(/  q1,  q2,  q3 /)
    dR(3,:,3) = 2*(/ -q0,  q3, -q2 /)
    dR(1,:,4) = 2*(/ -q3, -q0,  q1 /)
    dR(2,:,4) = 2*(/  q0, -q3,  q2 /)
    dR(3,:,4) = 2*(/  q1,  q2,  q3 /)
  END SUBROUTINE ROTATION

END MODULE greenhill_rod

SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  USE greenhill_rod
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, IJAC, ICP(*)
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,*), DFDP(NDIM,*)

  DOUBLE PRECISION m(3), NF(3), q(4), c(3), k(3), n(3), R(3,3), dR(3,3,4)
  DOUBLE PRECISION G(13), dG(13,13), L
  INTEGER j

  L = PAR(4)
  c = (/ 1.d0, 1.d0 + PAR(2), PAR(3) /)
  m = U(1:3); NF = U(4:6); q = U(7:10)
  k = m / c
  CALL ROTATION(q, R, dR)
  n = MATMUL(TRANSPOSE(R), NF)

  ! G = dU/ds
  G(1) = -(k(2)*m(3) - k(3)*m(2)) + n(2)
  G(2) = -(k(3)*m(1) - k(1)*m(3)) - n(1)
  G(3) = -(k(1)*m(2) - k(2)*m(1))
  G(4:6) = 0.d0
  G(7) = -0.5d0*(q(2)*k(1) + q(3)*k(2) + q(4)*k(3))
  G(8) = 0.5d0*(q(1)*k(1) + q(3)*k(3) - q(4)*k(2))
  G(9) = 0.5d0*(q(1)*k(2) + q(4)*k(1) - q(2)*k(3))
  G(10) = 0.5d0*(q(1)*k(3) + q(2)*k(2) - q(3)*k(1))
  G(11:13) = R(:,3)
  F = L*G

  IF (IJAC == 0) RETURN

  dG = 0.d0
  ! moments: d/dm (kappa = m / c)
  dG(1,2) = -m(3)/c(2) + m(3)/c(3)
  dG(1,3) = -m(2)/c(2) + m(2)/c(3)
  dG(2,1) = -m(3)/c(3) + m(3)
  dG(2,3) = -m(1)/c(3) + m(1)
  dG(3,1) = -m(2) + m(2)/c(2)
  dG(3,2) = -m(1) + m(1)/c(2)
  ! moments: d/dN and d/dq of n = R^T N (rows 2 and 1 of n)
  dG(1,4:6) = R(:,2)
  dG(2,4:6) = -R(:,1)
  DO j = 1, 4
     dG(1,6+j) = DOT_PRODUCT(dR(:,2,j), NF)
     dG(2,6+j) = -DOT_PRODUCT(dR(:,1,j), NF)
  END DO
  ! quaternion: d/dq
  dG(7,7:10)  = 0.5d0*(/ 0.d0, -k(1), -k(2), -k(3) /)
  dG(8,7:10)  = 0.5d0*(/ k(1), 0.d0, k(3), -k(2) /)
  dG(9,7:10)  = 0.5d0*(/ k(2), -k(3), 0.d0, k(1) /)
  dG(10,7:10) = 0.5d0*(/ k(3), k(2), -k(1), 0.d0 /)
  ! quaternion: d/dm = d/dkappa / c
  dG(7,1:3)  = -0.5d0*(/ q(2), q(3), q(4) /) / c
  dG(8,1:3)  = 0.5d0*(/ q(1), -q(4), q(3) /) / c
  dG(9,1:3)  = 0.5d0*(/ q(4), q(1), -q(2) /) / c
  dG(10,1:3) = 0.5d0*(/ -q(3), q(2), q(1) /) / c
  ! position
  DO j = 1, 4
     dG(11:13,6+j) = dR(:,3,j)
  END DO
  DFDU(1:13,1:13) = L*dG

  IF (IJAC == 1) RETURN

  DFDP(1:13,1) = 0.d0
  ! d/dEPS = d/dchi2: kappa2 = m2 / chi2
  DFDP(1:13,2) = 0.d0
  DFDP(1,2) = L*(m(3)*m(2)/c(2)**2)
  DFDP(3,2) = L*(-m(2)*m(1)/c(2)**2)
  DFDP(7,2) = L*0.5d0*q(3)*m(2)/c(2)**2
  DFDP(8,2) = L*0.5d0*q(4)*m(2)/c(2)**2
  DFDP(9,2) = -L*0.5d0*q(1)*m(2)/c(2)**2
  DFDP(10,2) = -L*0.5d0*q(2)*m(2)/c(2)**2
  ! d/dCHI3: kappa3 = m3 / chi3
  DFDP(1:13,3) = 0.d0
  DFDP(1,3) = -L*m(2)*m(3)/c(3)**2
  DFDP(2,3) = L*m(3)*m(1)/c(3)**2
  DFDP(7,3) = L*0.5d0*q(4)*m(3)/c(3)**2
  DFDP(8,3) = -L*0.5d0*q(3)*m(3)/c(3)**2
  DFDP(9,3) = L*0.5d0*q(2)*m(3)/c(3)**2
  DFDP(10,3) = -L*0.5d0*q(1)*m(3)/c(3)**2
  ! d/dL
  DFDP(1:13,4) = G
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  ! The straight rod along z, uniformly twisted by PAR(1) (here 0).
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION phi

  PAR(1) = 0.d0
  PAR(2) = 1.d-2
  PAR(3) = 1.d0
  PAR(4) = 1.d0
  phi = PAR(1)*T
  U = 0.d0
  U(3) = PAR(3)*PAR(1)/PAR(4)
  U(7) = COS(phi/2)
  U(10) = SIN(phi/2)
  U(13) = PAR(4)*T
END SUBROUTINE STPNT

SUBROUTINE BCND(NDIM,PAR,ICP,NBC,U0,U1,FB,IJAC,DBC)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), NBC, IJAC
  DOUBLE PRECISION, INTENT(IN) :: PAR(*), U0(NDIM), U1(NDIM)
  DOUBLE PRECISION, INTENT(OUT) :: FB(NBC)
  DOUBLE PRECISION, INTENT(INOUT) :: DBC(NBC,*)
  DOUBLE PRECISION c, s

  c = COS(PAR(1)/2)
  s = SIN(PAR(1)/2)
  ! s = -L/2: at the origin, frame = fixed frame (q = 1, which also fixes |q| = 1)
  FB(1:3) = U0(11:13)
  FB(4) = U0(7) - 1.d0
  FB(5:7) = U0(8:10)
  ! s = +L/2: on the z axis, sliding under zero axial force, frame turned by TWIST
  ! about z (vector part of conj(q_target) q = 0, in an equivalent combination)
  FB(8:9) = U1(11:12)
  FB(10) = U1(6)
  FB(11:12) = U1(8:9)
  FB(13) = s*U1(7) - c*U1(10)

  IF (IJAC == 0) RETURN
  DBC(1:NBC,1:2*NDIM) = 0.d0
  DBC(1,11) = 1.d0; DBC(2,12) = 1.d0; DBC(3,13) = 1.d0
  DBC(4,7) = 1.d0; DBC(5,8) = 1.d0; DBC(6,9) = 1.d0; DBC(7,10) = 1.d0
  DBC(8,NDIM+11) = 1.d0; DBC(9,NDIM+12) = 1.d0
  DBC(10,NDIM+6) = 1.d0
  DBC(11,NDIM+8) = 1.d0; DBC(12,NDIM+9) = 1.d0
  DBC(13,NDIM+7) = s; DBC(13,NDIM+10) = -c

  IF (IJAC == 1) RETURN
  DBC(1:NBC,2*NDIM+1:2*NDIM+6) = 0.d0
  DBC(13,2*NDIM+1) = 0.5d0*(c*U1(7) + s*U1(10))
END SUBROUTINE BCND

SUBROUTINE PVLS(NDIM,U,PAR)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: PAR(*)
  DOUBLE PRECISION, EXTERNAL :: GETP

  PAR(5) = GETP('BV1', 13, U)
  PAR(6) = GETP('BV0', 3, U)
END SUBROUTINE PVLS

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT
