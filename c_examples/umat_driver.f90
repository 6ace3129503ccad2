! umat_driver.f90: call the library's UMAT the way Abaqus/Standard does.
!
! Build (from the repository root, after `cargo build --release`):
!   gfortran c_examples/umat_driver.f90 -Ltarget/release -ltonge_ramesh \
!            -Wl,-rpath,$PWD/target/release -o umat_driver
!
! PROPS is the library's native property array (here the basalt preset, fetched through the
! C ABI with ISO_C_BINDING; an input deck would list the same numbers under *USER MATERIAL),
! NSTATV is the library's state length + 1 (the last slot, umat_status, receives the status
! of each increment: 0 ok, 1 unreliable, < 0 an error), and STATEV starts at zero as in
! Abaqus: the first call initialises it. One integration point is driven in uniaxial strain,
! DFGRD1 = diag(1 - e, 1, 1), first by one increment of 0.1 %, then by a ramp to 1 %.
program umat_driver
  use, intrinsic :: iso_c_binding
  implicit none

  interface
    function tr_props_len() bind(c, name='tr_props_len') result(n)
      import :: c_size_t
      integer(c_size_t) :: n
    end function
    function tr_props_preset(name, props, len) bind(c, name='tr_props_preset') result(rc)
      import :: c_char, c_double, c_size_t, c_int
      character(kind=c_char), dimension(*), intent(in) :: name
      real(c_double), dimension(*), intent(out) :: props
      integer(c_size_t), value :: len
      integer(c_int) :: rc
    end function
    function tr_material_new(props, len, out, msg, msg_len) &
        bind(c, name='tr_material_new') result(rc)
      import :: c_double, c_size_t, c_ptr, c_char, c_int
      real(c_double), dimension(*), intent(in) :: props
      integer(c_size_t), value :: len
      type(c_ptr), intent(out) :: out
      character(kind=c_char), dimension(*) :: msg
      integer(c_size_t), value :: msg_len
      integer(c_int) :: rc
    end function
    function tr_material_state_len(m) bind(c, name='tr_material_state_len') result(n)
      import :: c_ptr, c_size_t
      type(c_ptr), value :: m
      integer(c_size_t) :: n
    end function
    subroutine tr_material_free(m) bind(c, name='tr_material_free')
      import :: c_ptr
      type(c_ptr), value :: m
    end subroutine
  end interface

  external :: umat

  integer, parameter :: dp = kind(1.0d0)
  integer, parameter :: ndi = 3, nshr = 3, ntens = 6
  character(len=80) :: cmname
  character(kind=c_char, len=256) :: msg
  real(dp), allocatable :: props(:), statev(:)
  real(dp) :: stress(ntens), ddsdde(ntens, ntens), ddsddt(ntens), drplde(ntens)
  real(dp) :: stran(ntens), dstran(ntens), time(2), predef(1), dpred(1), coords(3)
  real(dp) :: drot(3, 3), dfgrd0(3, 3), dfgrd1(3, 3)
  real(dp) :: sse, spd, scd, rpl, drpldt, dtime, temp, dtemp, pnewdt, celent
  integer :: nstatv, nprops, noel, npt, layer, kspt, jstep(4), kinc, k
  type(c_ptr) :: handle

  nprops = int(tr_props_len())
  allocate (props(nprops))
  if (tr_props_preset('basalt'//c_null_char, props, int(nprops, c_size_t)) /= 0) stop 1
  if (tr_material_new(props, int(nprops, c_size_t), handle, msg, int(len(msg), c_size_t)) &
      /= 0) then
    print '(a)', trim(msg)
    stop 1
  end if
  ! The library's state, then the umat_status slot (tr_umat_nstatv in C).
  nstatv = int(tr_material_state_len(handle)) + 1
  call tr_material_free(handle)
  allocate (statev(nstatv))

  cmname = '@ABAQUS_TONGE_RAMESH'
  statev = 0.0_dp
  stress = 0.0_dp
  sse = 0.0_dp; spd = 0.0_dp; scd = 0.0_dp
  stran = 0.0_dp; dstran = 0.0_dp; time = 0.0_dp; predef = 0.0_dp; dpred = 0.0_dp
  coords = 0.0_dp; drot = 0.0_dp; celent = 1.0e-3_dp
  temp = 0.0_dp; dtemp = 0.0_dp
  noel = 1; npt = 1; layer = 1; kspt = 1; jstep = 1; kinc = 1
  dfgrd0 = 0.0_dp
  do k = 1, 3
    dfgrd0(k, k) = 1.0_dp
  end do
  dfgrd1 = dfgrd0
  dfgrd1(1, 1) = 1.0_dp - 1.0e-3_dp
  dtime = 1.0e-7_dp
  pnewdt = 1.0_dp

  call umat(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, &
            stran, dstran, time, dtime, temp, dtemp, predef, dpred, cmname, &
            ndi, nshr, ntens, nstatv, props, nprops, coords, drot, pnewdt, &
            celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, jstep, kinc)
  if (pnewdt < 1.0_dp) then
    print '(a)', 'umat asked for a smaller increment'
    stop 1
  end if
  print '(a, es17.9)', 'sigma11_pa = ', stress(1)
  print '(a, es17.9)', 'sigma22_pa = ', stress(2)
  print '(a, es17.9)', 'ddsdde11_pa = ', ddsdde(1, 1)
  print '(a, es17.9)', 'ddsdde44_pa = ', ddsdde(4, 4)
  print '(a, es17.9)', 'temperature_k = ', temp
  print '(a, es17.9)', 'sse_j_kg = ', sse

  ! A ramp to 1 % axial compression in 10 increments from a fresh point; an increment that
  ! asks for a cut (PNEWDT < 1) is redone in two halves, as Abaqus would.
  statev = 0.0_dp
  stress = 0.0_dp
  dfgrd1 = dfgrd0
  print '(a12, 2a16, a12)', 'strain', 'sigma11 [Pa]', 'DDSDDE11 [Pa]', 'damage'
  do k = 1, 10
    call advance(1.0e-3_dp * k, 1.0e-7_dp)
    print '(es12.4, 2es16.6, es12.4)', 1.0e-3_dp * k, stress(1), ddsdde(1, 1), statev(2)
  end do

contains

  recursive subroutine advance(strain, dt)
    real(dp), intent(in) :: strain, dt
    real(dp) :: keep_stress(ntens), keep_statev(nstatv), keep_f(3, 3), start
    keep_stress = stress
    keep_statev = statev
    keep_f = dfgrd1
    dfgrd0 = dfgrd1
    dfgrd1(1, 1) = 1.0_dp - strain
    dtime = dt
    pnewdt = 1.0_dp
    call umat(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, &
              stran, dstran, time, dtime, temp, dtemp, predef, dpred, cmname, &
              ndi, nshr, ntens, nstatv, props, nprops, coords, drot, pnewdt, &
              celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, jstep, kinc)
    if (pnewdt < 1.0_dp .and. dt > 1.0e-12_dp) then
      stress = keep_stress
      statev = keep_statev
      dfgrd1 = keep_f
      start = 1.0_dp - keep_f(1, 1)
      call advance(0.5_dp * (start + strain), 0.5_dp * dt)
      call advance(strain, 0.5_dp * dt)
    end if
  end subroutine advance

end program umat_driver
