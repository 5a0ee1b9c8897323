!----------------------------------------------------------------------
!   elastica : the pinned-pinned planar Euler elastica under the compressive
!              dead load P, for the AUTO-07p side of benchmarks/bench_auto.py
!              (rodbvp issue 12, item 5).
!
!   An inextensible rod of length L and bending stiffness B = 1 in the x-z
!   plane, arclength s in [-L/2, L/2], AUTO's t = s/L + 1/2; psi is the angle
!   of the tangent e3 = (sin psi, 0, cos psi) from the z axis.  Both ends on the
!   z axis, moment free (pinned), the first at the origin; the force (the force
!   exerted by the part at larger s on the part at smaller s) is the constant
!   F = (Fx, -P): compression P along z, Fx the reaction that keeps the second
!   end on the axis.  This is rodbvp.problems.straight_rod.elastica_pinned.
!
!   States: U(1) psi, U(2) m = B psi' (bending moment about y), U(3) x,
!   U(4) z, U(5) Fx (constant); moment balance m' + (e3 x F).y = 0:
!     psi' = m,  m' = -P sin psi - Fx cos psi,  x' = sin psi,  z' = cos psi,  Fx' = 0.
!
!   Parameters: PAR(1) P (the continuation parameter), PAR(2) L; output only:
!   PAR(5) ROT = psi(-L/2) (the end rotation theta0 of the exact solution
!   sqrt(P) L = 2 K(sin(theta0/2))), PAR(6) ZEND = z(L/2).
!----------------------------------------------------------------------

SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, IJAC, ICP(*)
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,*), DFDP(NDIM,*)
  DOUBLE PRECISION P, L, s, c, G(5)

  P = PAR(1)
  L = PAR(2)
  s = SIN(U(1))
  c = COS(U(1))
  G = (/ U(2), -P*s - U(5)*c, s, c, 0.d0 /)
  F = L*G

  IF (IJAC == 0) RETURN
  DFDU(1:5,1:5) = 0.d0
  DFDU(1,2) = L
  DFDU(2,1) = L*(-P*c + U(5)*s)
  DFDU(2,5) = -L*c
  DFDU(3,1) = L*c
  DFDU(4,1) = -L*s

  IF (IJAC == 1) RETURN
  DFDP(1:5,1) = 0.d0
  DFDP(2,1) = -L*s
  DFDP(1:5,2) = G
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  ! The straight rod along z, unloaded.
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T

  PAR(1) = 0.d0
  PAR(2) = 1.d0
  U = 0.d0
  U(4) = PAR(2)*T
END SUBROUTINE STPNT

SUBROUTINE BCND(NDIM,PAR,ICP,NBC,U0,U1,FB,IJAC,DBC)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), NBC, IJAC
  DOUBLE PRECISION, INTENT(IN) :: PAR(*), U0(NDIM), U1(NDIM)
  DOUBLE PRECISION, INTENT(OUT) :: FB(NBC)
  DOUBLE PRECISION, INTENT(INOUT) :: DBC(NBC,*)

  ! moment free at both ends, first end at the origin, second on the z axis
  FB = (/ U0(2), U1(2), U0(3), U0(4), U1(3) /)

  IF (IJAC == 0) RETURN
  DBC(1:NBC,1:2*NDIM+2) = 0.d0
  DBC(1,2) = 1.d0
  DBC(2,NDIM+2) = 1.d0
  DBC(3,3) = 1.d0
  DBC(4,4) = 1.d0
  DBC(5,NDIM+3) = 1.d0
END SUBROUTINE BCND

SUBROUTINE PVLS(NDIM,U,PAR)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: PAR(*)
  DOUBLE PRECISION, EXTERNAL :: GETP

  PAR(5) = GETP('BV0', 1, U)
  PAR(6) = GETP('BV1', 4, U)
END SUBROUTINE PVLS

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT
