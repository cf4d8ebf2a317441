<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="UuvTmvSeparation" instantiationToken="{9c172aff-07f7-6590-ba19-f9dc0152b231}" description="Coupled planar dynamics of a UUV ejecting a trans-medium vehicle through a launch tube (Chen et al., Drones 2024, 8, 533)" generationTool="uuv-tmv-fmu 0.2.0 on fmi-export" version="0.2.0" license="MIT OR Apache-2.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="UuvTmvSeparation" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="kg.m">
      <BaseUnit kg="1" m="1"/>
    </Unit>
    <Unit name="N.m.s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit />
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="1/rad">
      <BaseUnit rad="-1"/>
    </Unit>
    <Unit name="1/rad2">
      <BaseUnit rad="-2"/>
    </Unit>
    <Unit name="1/rad3">
      <BaseUnit rad="-3"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="m2" unit="m2"/>
    <Float64Type name="m3" unit="m3"/>
    <Float64Type name="1" unit="1"/>
    <Float64Type name="1/rad" unit="1/rad"/>
    <Float64Type name="1/rad2" unit="1/rad2"/>
    <Float64Type name="1/rad3" unit="1/rad3"/>
    <Float64Type name="kg/m3" unit="kg/m3"/>
    <Float64Type name="m/s2" unit="m/s2"/>
    <Float64Type name="m/s" unit="m/s"/>
    <Float64Type name="rad/s in deg/s" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="kg/s" unit="kg/s"/>
    <Float64Type name="kg.m" unit="kg.m"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N.s" unit="N.s"/>
    <Float64Type name="N.m.s" unit="N.m.s"/>
    <Float64Type name="J" unit="J"/>
    <EnumerationType name="water_pressure_modelType">
      <Item name="paper" value="0"/>
      <Item name="exact" value="1"/>
    </EnumerationType>
    <EnumerationType name="validity_actionType">
      <Item name="warn" value="0"/>
      <Item name="stop" value="1"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Phase changes: release, bottom stop, exit, broach"/>
    <Category name="logStatusWarning" description="Messages with status fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi3Discard"/>
    <Category name="logStatusError" description="Messages with status fmi3Error or fmi3Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.83" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1048576" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="m_u" valueReference="0" description="UUV mass m_u [paper Table 2]." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0.0" max="100000000.0" start="5975.0"/>
    <Float64 name="m_t" valueReference="1" description="TMV mass m_t [paper Table 2]." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0.0" max="100000000.0" start="1195.0"/>
    <Float64 name="J_u" valueReference="2" description="UUV pitch moment of inertia J_u about its CoM [paper Table 2]." causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" min="0.0" max="10000000000.0" start="9497.4"/>
    <Float64 name="J_t" valueReference="3" description="TMV pitch moment of inertia J_t about its CoM [paper Table 2]." causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" min="0.0" max="10000000000.0" start="2050.0"/>
    <Float64 name="sigma" valueReference="4" description="Tube mounting angle σ between x_B and the tube axis e; in (0, π): the tube points out of the upper hull [paper Table 4]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="0.0" max="3.141592653589793" start="1.0471975511965976"/>
    <Float64 name="x_sp" valueReference="5" description="Tube bottom o_C in the UUV body frame B, x [assumed, calibrated to Table 5]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-1000.0" max="1000.0" start="-0.38078"/>
    <Float64 name="y_sp" valueReference="6" description="Tube bottom o_C in the UUV body frame B, y [assumed, calibrated to Table 5]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-1000.0" max="1000.0" start="-0.681"/>
    <Float64 name="s0" valueReference="7" description="Stowed TMV CoM distance s0 from the tube bottom along the tube axis [paper Table 4]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="0.8866"/>
    <Float64 name="tube_length" valueReference="8" description="Tube length, bottom to mouth [assumed: nose flush with the mouth at s0]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="1.6131"/>
    <Float64 name="tmv_length" valueReference="9" description="TMV length L_t [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="1.453"/>
    <Float64 name="tmv_cg" valueReference="10" description="TMV CoM measured from its tail along its axis [assumed: mid-length]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="0.7265"/>
    <Float64 name="tmv_diameter" valueReference="11" description="TMV diameter d_t [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="100.0" start="0.1131"/>
    <Float64 name="S_ref" valueReference="12" description="UUV hydrodynamic reference area S [paper Table 4]." causality="parameter" variability="fixed" initial="exact" declaredType="m2" min="0.0" max="10000.0" start="1.7671"/>
    <Float64 name="l_ref" valueReference="13" description="UUV hydrodynamic reference length l [paper Table 4]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="5.0"/>
    <Float64 name="V_u" valueReference="14" description="UUV displaced volume V_u [paper Table 4]." causality="parameter" variability="fixed" initial="exact" declaredType="m3" min="0.0" max="1000000.0" start="7.169"/>
    <Float64 name="C_Q0" valueReference="15" description="UUV drag coefficient C_Q0 of C_Q(α) = C_Q0 + C_Qa α + C_Qa2 α²; drag opposes the motion, so ≥ 0 [calibrated]. The upper bound only keeps the drag finite (a hull's C_Q0 is below 1; the reliability tests drive the step's work bound with an absurd 2.7e12)." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="10000000000000.0" start="0.07"/>
    <Float64 name="C_Qa" valueReference="16" description="UUV drag coefficient C_Qa (per rad) [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="C_Qa2" valueReference="17" description="UUV drag coefficient C_Qa2 (per rad²) [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad2" min="-1000.0" max="1000.0" start="0.42627"/>
    <Float64 name="C_Ya" valueReference="18" description="UUV lift coefficient C_Ya of C_Y(α) = C_Ya α + C_Ya2 α² + C_Ya3 α³ [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad" min="-1000.0" max="1000.0" start="0.015561"/>
    <Float64 name="C_Ya2" valueReference="19" description="UUV lift coefficient C_Ya2 [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad2" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="C_Ya3" valueReference="20" description="UUV lift coefficient C_Ya3 [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad3" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="C_M0" valueReference="21" description="UUV pitch-moment coefficient C_M0 of C_M(α) = C_M0 + C_Ma α, nose up positive [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="-1000.0" max="1000.0" start="-0.0025174"/>
    <Float64 name="C_Ma" valueReference="22" description="UUV pitch-moment coefficient C_Ma (per rad) [calibrated]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad" min="-1000.0" max="1000.0" start="0.0462"/>
    <Float64 name="X_udot" valueReference="23" description="UUV surge added-mass derivative X_udot (SNAME, ≤ 0; 0: none, as in the paper)." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="-100000000.0" max="0.0" start="0.0"/>
    <Float64 name="Z_wdot" valueReference="24" description="UUV heave added-mass derivative Z_wdot, along y_B (≤ 0)." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="-100000000.0" max="0.0" start="0.0"/>
    <Float64 name="M_qdot" valueReference="25" description="UUV pitch added-mass derivative M_qdot (≤ 0)." causality="parameter" variability="fixed" initial="exact" declaredType="kg.m2" min="-10000000000.0" max="0.0" start="0.0"/>
    <Float64 name="C_Dt" valueReference="26" description="TMV axial drag coefficient on its cross-section [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="100.0" start="0.3"/>
    <Float64 name="C_Nt" valueReference="27" description="TMV cross-flow drag coefficient per unit length on its diameter [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="100.0" start="1.2"/>
    <Enumeration name="water_pressure_model" valueReference="28" description="Hydrostatic load on the exited TMV part: paper (Eqs. 74-82) or exact. (0 paper, 1 exact)" causality="parameter" variability="fixed" initial="exact" declaredType="water_pressure_modelType" min="0" max="1" start="0"/>
    <Float64 name="rho" valueReference="29" description="Water density ρ [our analysis: ρ V_u equals the system mass at 1000]." causality="parameter" variability="fixed" initial="exact" declaredType="kg/m3" min="0.0" max="20000.0" start="1000.0"/>
    <Float64 name="g" valueReference="30" description="Gravitational acceleration g." causality="parameter" variability="fixed" initial="exact" declaredType="m/s2" min="0.0" max="100.0" start="9.81"/>
    <Float64 name="depth0" valueReference="31" description="Initial depth of the UUV CoM below the free surface (y0 = −depth0) [paper §4.1]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="12000.0" start="10.0"/>
    <Float64 name="x0" valueReference="32" description="Initial UUV CoM x in the inertial frame A." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-10000000.0" max="10000000.0" start="0.0"/>
    <Float64 name="vx0" valueReference="33" description="Initial UUV CoM velocity x in A [paper Table 3]." causality="parameter" variability="fixed" initial="exact" declaredType="m/s" min="-100.0" max="100.0" start="0.8"/>
    <Float64 name="vy0" valueReference="34" description="Initial UUV CoM velocity y in A." causality="parameter" variability="fixed" initial="exact" declaredType="m/s" min="-100.0" max="100.0" start="0.0"/>
    <Float64 name="eta0" valueReference="35" description="Initial UUV pitch angle η0 [paper Table 3]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="-1.5707963267948966" max="1.5707963267948966" start="0.17453292519943295"/>
    <Float64 name="etad0" valueReference="36" description="Initial UUV pitch rate." causality="parameter" variability="fixed" initial="exact" declaredType="rad/s in deg/s" min="-100.0" max="100.0" start="0.0"/>
    <Boolean name="hydrodynamics_enabled" valueReference="37" description="Hydrodynamic loads on (UUV polynomials, TMV drag)." causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Boolean name="hydrostatics_enabled" valueReference="38" description="Hydrostatic loads on (gravity, buoyancy, water pressure)." causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="rtol" valueReference="39" description="Integrator relative tolerance (a master's fmi2SetupExperiment tolerance replaces it)." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="0.1" start="1e-9"/>
    <Float64 name="atol" valueReference="40" description="Integrator absolute tolerance." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="1.0" start="1e-12"/>
    <Int32 name="max_rhs_per_advance" valueReference="85" description="Work bound of one advance (one FMU DoStep): the most right-hand-side evaluations it may take before it gives up and leaves the plant where it was (the FMU returns fmi2Discard). A bound on work, not on the clock; the whole reference scenario takes a few hundred (docs/performance.md)." causality="parameter" variability="fixed" initial="exact" min="100" max="1000000000" start="1000000"/>
    <Float64 name="tank_x" valueReference="86" description="Compensating tank: water CoM x_b in the UUV body frame B [assumed: at the tube bottom o_C, so the water taken in replaces the ejected TMV's weight close to where it was carried and the trim moment stays small]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-1000.0" max="1000.0" start="-0.38078"/>
    <Float64 name="tank_y" valueReference="87" description="Compensating tank: water CoM y_b in B [assumed: at the tube bottom o_C]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-1000.0" max="1000.0" start="-0.681"/>
    <Float64 name="tank_capacity" valueReference="88" description="Compensating tank capacity [assumed: more than the k_m = 5 TMV's 1195 kg]." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0.0" max="100000000.0" start="1500.0"/>
    <Float64 name="tank_m0" valueReference="89" description="Water in the compensating tank at t = 0 [assumed: empty, so the paper's Table 5 is unchanged]." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0.0" max="100000000.0" start="0.0"/>
    <Float64 name="q_max" valueReference="90" description="Largest flooding or blowing rate of the compensating tank [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="kg/s" min="0.0" max="1000000.0" start="200.0"/>
    <Enumeration name="validity_action" valueReference="94" description="What the plant does when a validity flag is first raised: warn (record it, log one warning, go on) or stop (the step ends with an error naming the flag). (0 warn, 1 stop)" causality="parameter" variability="fixed" initial="exact" declaredType="validity_actionType" min="0" max="1" start="0"/>
    <Float64 name="alpha_fit_max" valueReference="95" description="Largest |α| of the UUV's hydrodynamic polynomials: beyond it the loads blend into the cross-flow model (`alpha_blend`, `C_dc`) and the flag `alpha_out_of_range` is raised (beyond the fitted data) [paper: the CFD α-sweep that C_Q, C_Y, C_M were fitted to spans ±15°; docs/physics.md]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="0.0" max="3.141592653589793" start="0.2617993877991494"/>
    <Float64 name="Z_qdot" valueReference="110" description="UUV heave–pitch added-mass coupling Z_qdot = M_wdot (force along y_B per unit pitch acceleration; symmetric in potential flow; 0: none, as in the paper; `hydro-fit --apply` fills it from a PMM test; bounded like `X_udot`, `Z_wdot`: up to 1e8 kg at a metre's lever)." causality="parameter" variability="fixed" initial="exact" declaredType="kg.m" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Boolean name="tmv_added_mass" valueReference="111" description="TMV added mass on: cross-flow strip theory on its exited length while it leaves the tube, and its free-body added mass after the exit (off: none, as in the paper)." causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="tmv_Ca" valueReference="112" description="TMV cross-flow added-mass coefficient C_a of a = C_a ρ π d_t²/4 per metre [slender-body theory: 1 for a circular section; used when `tmv_added_mass`]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="10.0" start="1.0"/>
    <Float64 name="tmv_k1" valueReference="113" description="TMV axial added-mass coefficient k₁ of ρ ∇_t [Lamb's k₁ of a prolate spheroid of the default TMV's slenderness L_t/d_t = 12.85; used when `tmv_added_mass`]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="1.0" start="0.013935"/>
    <Float64 name="hull_length" valueReference="114" description="UUV hull length, the envelope the tube, its mouth and the tank must lie in and the validity checks use (a cylinder centred on the CoM); `l_ref` is only the coefficients' reference length [paper Table 4: l = 5 m]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="5.0"/>
    <Float64 name="hull_diameter" valueReference="115" description="UUV hull diameter D of that envelope; `S_ref` is only the coefficients' reference area [paper Table 4: S = 1.7671 m² is the frontal area π D²/4 of D = 1.5 m]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="100.0" start="1.5"/>
    <Float64 name="alpha_blend" valueReference="116" description="Width of the band beyond `alpha_fit_max` over which the UUV's polynomials blend (value and slope continuous) into the slender-body cross-flow model valid to ±180° [assumed: a short extrapolation of the fit; docs/physics.md]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="0.0" max="3.141592653589793" start="0.08726646259971647"/>
    <Float64 name="C_dc" valueReference="117" description="Cross-flow drag coefficient C_dc of the UUV's hull section (on its diameter, per metre of `hull_length`) in the large-α model [Hoerner, Fluid-Dynamic Drag (1965), circular cylinder, subcritical: 1.2; assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="0.0" max="100.0" start="1.2"/>
    <Boolean name="alpha_crossflow" valueReference="118" description="Loads beyond the fitted α range from the slender-body cross-flow model (blended in over `alpha_blend`, valid to ±180°); off: the polynomials extrapolated, as in the paper (its Table 5 separation reaches |α| = 85°, so the default keeps them)." causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="munk_in_fit" valueReference="119" description="The UUV's fitted C_M(α) already holds the steady Munk moment (steady CFD): the added mass's velocity wrench leaves out −(a22 − a11) u w while the hydrodynamics are on (off: the full Kirchhoff wrench, which counts it twice with steady-CFD coefficients; docs/physics.md)." causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="f_sep" valueReference="41" description="Separation force f on the TMV along the tube axis (reaction on the UUV); the latch releases when it first turns positive." causality="input" variability="continuous" declaredType="N" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Float64 name="M_elev" valueReference="42" description="Elevator pitch moment M_δe on the UUV (nose up positive)." causality="input" variability="continuous" declaredType="N.m" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Float64 name="T_thrust" valueReference="43" description="Thrust T along the UUV x_B axis through its CoM." causality="input" variability="continuous" declaredType="N" min="-10000000.0" max="10000000.0" start="0.0"/>
    <Float64 name="current_x" valueReference="44" description="Water current velocity x in A (hydrodynamic loads use velocities relative to it)." causality="input" variability="continuous" declaredType="m/s" min="-20.0" max="20.0" start="0.0"/>
    <Float64 name="current_y" valueReference="45" description="Water current velocity y in A." causality="input" variability="continuous" declaredType="m/s" min="-20.0" max="20.0" start="0.0"/>
    <Float64 name="q_ballast" valueReference="91" description="Compensating-tank flow q (+ floods, − blows); the plant clips it to ±q_max and to zero at empty (q &lt; 0) and full (q &gt; 0)." causality="input" variability="continuous" declaredType="kg/s" min="-1000000.0" max="1000000.0" start="0.0"/>
    <Float64 name="x_u" valueReference="46" description="UUV CoM x in A" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="y_u" valueReference="47" description="UUV CoM y in A (up positive; depth = -y_u)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="eta" valueReference="48" description="UUV pitch angle" causality="output" variability="continuous" declaredType="rad in deg"/>
    <Float64 name="vx_u" valueReference="49" description="UUV CoM velocity x in A" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="vy_u" valueReference="50" description="UUV CoM velocity y in A" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="etad" valueReference="51" description="UUV pitch rate" causality="output" variability="continuous" declaredType="rad/s in deg/s"/>
    <Float64 name="alpha" valueReference="52" description="UUV angle of attack" causality="output" variability="continuous" declaredType="rad in deg"/>
    <Float64 name="theta" valueReference="53" description="UUV trajectory angle" causality="output" variability="continuous" declaredType="rad in deg"/>
    <Float64 name="s" valueReference="54" description="TMV CoM distance from the tube bottom along the tube axis" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="sd" valueReference="55" description="Rate of s" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="x_t" valueReference="56" description="TMV CoM x in A" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="y_t" valueReference="57" description="TMV CoM y in A" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="vx_t" valueReference="58" description="TMV CoM velocity x in A" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="vy_t" valueReference="59" description="TMV CoM velocity y in A" causality="output" variability="continuous" declaredType="m/s"/>
    <Float64 name="eta_t" valueReference="60" description="TMV axis angle in A" causality="output" variability="continuous" declaredType="rad in deg"/>
    <Float64 name="etad_t" valueReference="61" description="TMV pitch rate" causality="output" variability="continuous" declaredType="rad/s in deg/s"/>
    <Float64 name="Fu_xB" valueReference="62" description="UUV hydraulic force (hydrodynamics + buoyancy), x_B" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Fu_yB" valueReference="63" description="UUV hydraulic force (hydrodynamics + buoyancy), y_B" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Mu" valueReference="64" description="UUV hydrodynamic pitch moment about its CoM" causality="output" variability="continuous" declaredType="N.m"/>
    <Float64 name="Ft_xB" valueReference="65" description="TMV hydraulic force (water pressure + hydrodynamics), x_B" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Ft_yB" valueReference="66" description="TMV hydraulic force, y_B" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Ft_xC" valueReference="67" description="TMV hydraulic force, x_C (along the tube axis)" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Ft_yC" valueReference="68" description="TMV hydraulic force, y_C" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="Mt" valueReference="69" description="TMV hydraulic moment about its CoM" causality="output" variability="continuous" declaredType="N.m"/>
    <Int32 name="phase" valueReference="70" description="0 stowed, 1 in tube, 2 separated" causality="output" variability="discrete"/>
    <Float64 name="t_release" valueReference="71" description="Time the latch released (NaN before)" causality="output" variability="discrete" declaredType="s"/>
    <Float64 name="t_exit" valueReference="72" description="Time the TMV tail passed the mouth (NaN before)" causality="output" variability="discrete" declaredType="s"/>
    <Float64 name="t_L" valueReference="73" description="Separation duration t_exit - t_release" causality="output" variability="discrete" declaredType="s"/>
    <Float64 name="d_eta" valueReference="74" description="UUV pitch change from release to exit" causality="output" variability="discrete" declaredType="rad in deg"/>
    <Float64 name="v_s" valueReference="75" description="Slide rate s-dot at exit (the paper's v_s)" causality="output" variability="discrete" declaredType="m/s"/>
    <Float64 name="v_t_exit" valueReference="76" description="TMV absolute speed |v_t| at exit (renamed from v_s_abs)" causality="output" variability="discrete" declaredType="m/s"/>
    <Float64 name="impulse_sep" valueReference="77" description="Separation impulse: integral of f_sep while the TMV is in the tube (renamed from J_h)" causality="output" variability="discrete" declaredType="N.s"/>
    <Float64 name="t_broach" valueReference="78" description="Time the free TMV CoM reached the surface (NaN before)" causality="output" variability="discrete" declaredType="s"/>
    <Float64 name="vx_t_broach" valueReference="79" description="TMV velocity x at broach" causality="output" variability="discrete" declaredType="m/s"/>
    <Float64 name="vy_t_broach" valueReference="80" description="TMV velocity y at broach" causality="output" variability="discrete" declaredType="m/s"/>
    <Float64 name="T_trim" valueReference="81" description="Trim thrust at eta0, vx0 with the TMV stowed" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="N"/>
    <Float64 name="M_elev_trim" valueReference="82" description="Trim elevator moment at eta0, vx0 with the TMV stowed" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="N.m"/>
    <Float64 name="trim_residual" valueReference="83" description="Vertical force left over at the trim at eta0" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="N"/>
    <Float64 name="eta_trim" valueReference="84" description="Pitch angle of the full trim (vertical residual zero)" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="rad in deg"/>
    <Float64 name="m_ballast" valueReference="92" description="Water in the compensating tank" causality="output" variability="continuous" declaredType="kg"/>
    <Float64 name="q_ballast_eff" valueReference="93" description="Effective compensating-tank flow (q_ballast clipped to q_max, zero at empty or full)" causality="output" variability="continuous" declaredType="kg/s"/>
    <Boolean name="surface_proximity" valueReference="96" description="Validity: the UUV hull top (|x_B| &lt;= hull_length/2, |y_B| &lt;= D/2, D = hull_diameter) is less than one hull diameter D below the free surface (validity bit 0)" causality="output" variability="discrete"/>
    <Boolean name="surface_breach" valueReference="97" description="Validity: the UUV CoM is above the free surface, y_u &gt; 0; the model has no free surface for the UUV (validity bit 1)" causality="output" variability="discrete"/>
    <Boolean name="alpha_out_of_range" valueReference="98" description="Validity: |alpha| of the UUV exceeds alpha_fit_max, the fitted range of the hydrodynamic polynomials (hydrodynamics on; validity bit 2)" causality="output" variability="discrete"/>
    <Boolean name="tmv_broached" valueReference="99" description="Validity: the TMV has broached; its outputs stay frozen at the broach (validity bit 3)" causality="output" variability="discrete"/>
    <Int32 name="validity" valueReference="100" description="Validity flags of the present state, a bitmask: 1 surface_proximity, 2 surface_breach, 4 alpha_out_of_range, 8 tmv_broached (0: inside the envelope)" causality="output" variability="discrete"/>
    <Int32 name="validity_ever" valueReference="101" description="Validity flags raised at any state sampled so far (sticky OR of validity, same bits): read it at the end of a run" causality="output" variability="discrete"/>
    <Float64 name="etad_min" valueReference="102" description="Least UUV pitch rate since the release, wherever it falls inside a step (NaN before the release)" causality="output" variability="continuous" declaredType="rad/s in deg/s"/>
    <Float64 name="sink_max" valueReference="103" description="Deepest sinking of the UUV below its height at the release, max(y_release - y_u) &gt;= 0 (NaN before)" causality="output" variability="continuous" declaredType="m"/>
    <Float64 name="P_x" valueReference="120" description="Total linear impulse x in A: bodies, the tank's water and the fluid's added mass (water-relative velocities); conserved in an ideal fluid with the ejection force internal" causality="output" variability="continuous" declaredType="N.s"/>
    <Float64 name="P_y" valueReference="121" description="Total linear impulse y in A: bodies, the tank's water and the fluid's added mass" causality="output" variability="continuous" declaredType="N.s"/>
    <Float64 name="L_z" valueReference="122" description="Total angular impulse about the inertial origin (positive nose up): bodies, the tank's water and the fluid's added mass" causality="output" variability="continuous" declaredType="N.m.s"/>
    <Float64 name="E_kin" valueReference="123" description="Total kinetic energy: bodies, the tank's water and the fluid's added mass; in an ideal fluid it changes by the ejection work" causality="output" variability="continuous" declaredType="J"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="46" dependencies=""/>
    <Output valueReference="47" dependencies=""/>
    <Output valueReference="48" dependencies=""/>
    <Output valueReference="49" dependencies=""/>
    <Output valueReference="50" dependencies=""/>
    <Output valueReference="51" dependencies=""/>
    <Output valueReference="52" dependencies="44 45"/>
    <Output valueReference="53" dependencies="44 45"/>
    <Output valueReference="54" dependencies=""/>
    <Output valueReference="55" dependencies=""/>
    <Output valueReference="56" dependencies=""/>
    <Output valueReference="57" dependencies=""/>
    <Output valueReference="58" dependencies=""/>
    <Output valueReference="59" dependencies=""/>
    <Output valueReference="60" dependencies=""/>
    <Output valueReference="61" dependencies=""/>
    <Output valueReference="62" dependencies="44 45"/>
    <Output valueReference="63" dependencies="44 45"/>
    <Output valueReference="64" dependencies="44 45"/>
    <Output valueReference="65" dependencies="44 45"/>
    <Output valueReference="66" dependencies="44 45"/>
    <Output valueReference="67" dependencies="44 45"/>
    <Output valueReference="68" dependencies="44 45"/>
    <Output valueReference="69" dependencies="44 45"/>
    <Output valueReference="70" dependencies=""/>
    <Output valueReference="71" dependencies=""/>
    <Output valueReference="72" dependencies=""/>
    <Output valueReference="73" dependencies=""/>
    <Output valueReference="74" dependencies=""/>
    <Output valueReference="75" dependencies=""/>
    <Output valueReference="76" dependencies=""/>
    <Output valueReference="77" dependencies=""/>
    <Output valueReference="78" dependencies=""/>
    <Output valueReference="79" dependencies=""/>
    <Output valueReference="80" dependencies=""/>
    <Output valueReference="92" dependencies=""/>
    <Output valueReference="93" dependencies="91"/>
    <Output valueReference="96" dependencies=""/>
    <Output valueReference="97" dependencies=""/>
    <Output valueReference="98" dependencies="44 45"/>
    <Output valueReference="99" dependencies=""/>
    <Output valueReference="100" dependencies="44 45"/>
    <Output valueReference="101" dependencies=""/>
    <Output valueReference="102" dependencies=""/>
    <Output valueReference="103" dependencies=""/>
    <Output valueReference="120" dependencies="44 45"/>
    <Output valueReference="121" dependencies="44 45"/>
    <Output valueReference="122" dependencies="44 45"/>
    <Output valueReference="123" dependencies="44 45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="51"/>
    <InitialUnknown valueReference="52"/>
    <InitialUnknown valueReference="53"/>
    <InitialUnknown valueReference="54"/>
    <InitialUnknown valueReference="55"/>
    <InitialUnknown valueReference="56"/>
    <InitialUnknown valueReference="57"/>
    <InitialUnknown valueReference="58"/>
    <InitialUnknown valueReference="59"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="63"/>
    <InitialUnknown valueReference="64"/>
    <InitialUnknown valueReference="65"/>
    <InitialUnknown valueReference="66"/>
    <InitialUnknown valueReference="67"/>
    <InitialUnknown valueReference="68"/>
    <InitialUnknown valueReference="69"/>
    <InitialUnknown valueReference="70"/>
    <InitialUnknown valueReference="71"/>
    <InitialUnknown valueReference="72"/>
    <InitialUnknown valueReference="73"/>
    <InitialUnknown valueReference="74"/>
    <InitialUnknown valueReference="75"/>
    <InitialUnknown valueReference="76"/>
    <InitialUnknown valueReference="77"/>
    <InitialUnknown valueReference="78"/>
    <InitialUnknown valueReference="79"/>
    <InitialUnknown valueReference="80"/>
    <InitialUnknown valueReference="81"/>
    <InitialUnknown valueReference="82"/>
    <InitialUnknown valueReference="83"/>
    <InitialUnknown valueReference="84"/>
    <InitialUnknown valueReference="92"/>
    <InitialUnknown valueReference="93"/>
    <InitialUnknown valueReference="96"/>
    <InitialUnknown valueReference="97"/>
    <InitialUnknown valueReference="98"/>
    <InitialUnknown valueReference="99"/>
    <InitialUnknown valueReference="100"/>
    <InitialUnknown valueReference="101"/>
    <InitialUnknown valueReference="102"/>
    <InitialUnknown valueReference="103"/>
    <InitialUnknown valueReference="120"/>
    <InitialUnknown valueReference="121"/>
    <InitialUnknown valueReference="122"/>
    <InitialUnknown valueReference="123"/>
  </ModelStructure>
</fmiModelDescription>
