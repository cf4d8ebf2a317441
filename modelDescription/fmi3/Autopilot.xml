<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Autopilot" instantiationToken="{eac5a7d9-d4b1-32cb-5594-9173b6c05436}" description="Sampled pitch/depth autopilot (PID with anti-windup) with a rate- and position-limited elevator" generationTool="fmu-autopilot 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Autopilot" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s.rad/m">
      <BaseUnit s="1" rad="1" m="-1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="kg/(m.s)">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="kg.s/m">
      <BaseUnit kg="1" m="-1" s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit />
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit rad="1" m="-1"/>
      <DisplayUnit name="deg/m" factor="57.29577951308232"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="1" unit="1"/>
    <Float64Type name="1/s" unit="1/s"/>
    <Float64Type name="rad/m" unit="rad/m"/>
    <Float64Type name="rad in deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s in deg/s" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="kg/m3" unit="kg/m3"/>
    <Float64Type name="m2" unit="m2"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="1/rad" unit="1/rad"/>
    <Float64Type name="m/s" unit="m/s"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="s.rad/m" unit="s.rad/m"/>
    <Float64Type name="kg/m" unit="kg/m"/>
    <Float64Type name="kg/(m.s)" unit="kg/(m.s)"/>
    <Float64Type name="kg.s/m" unit="kg.s/m"/>
    <Float64Type name="kg/s" unit="kg/s"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi3Discard"/>
    <Category name="logStatusError" description="Messages with status fmi3Error or fmi3Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1048576" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="sample_period" valueReference="0" description="Controller sample period T [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="10.0" start="0.01"/>
    <Float64 name="kp_pitch_pre" valueReference="1" description="Pitch P gain before separation (phase 0, 1), rad of deflection per rad of pitch error [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="-1000.0" max="1000.0" start="2.0"/>
    <Float64 name="ki_pitch_pre" valueReference="2" description="Pitch I gain before separation, rad per (rad s) [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1/s" min="-1000.0" max="1000.0" start="0.5"/>
    <Float64 name="kd_pitch_pre" valueReference="3" description="Pitch D gain before separation, rad per (rad/s) [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="-1000.0" max="1000.0" start="1.0"/>
    <Float64 name="kp_pitch_post" valueReference="4" description="Pitch P gain after separation (phase 2) [assumed: as before]." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="-1000.0" max="1000.0" start="2.0"/>
    <Float64 name="ki_pitch_post" valueReference="5" description="Pitch I gain after separation (phase 2) [assumed: as before]." causality="parameter" variability="fixed" initial="exact" declaredType="1/s" min="-1000.0" max="1000.0" start="0.5"/>
    <Float64 name="kd_pitch_post" valueReference="6" description="Pitch D gain after separation (phase 2) [assumed: as before]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="-1000.0" max="1000.0" start="1.0"/>
    <Float64 name="td_filter" valueReference="7" description="Time constant of the pitch-rate filter of the derivative term [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="10.0" start="0.05"/>
    <Float64 name="kp_depth" valueReference="8" description="Depth loop P gain: pitch command per m of depth error [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="rad/m" min="-10.0" max="10.0" start="0.1"/>
    <Float64 name="pitch_cmd_max" valueReference="9" description="Limit of the depth loop's pitch correction [assumed: 20 deg]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="0.0" max="1.5707963267948966" start="0.3490658503988659"/>
    <Boolean name="depth_loop_enabled" valueReference="10" description="Depth loop adds its correction to eta_cmd (false: eta_cmd alone)." causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="delta_max" valueReference="11" description="Elevator deflection limit [assumed: 25 deg]." causality="parameter" variability="fixed" initial="exact" declaredType="rad in deg" min="0.0" max="1.5707963267948966" start="0.4363323129985824"/>
    <Float64 name="delta_rate_max" valueReference="12" description="Elevator deflection rate limit [assumed: 10 deg/s]." causality="parameter" variability="fixed" initial="exact" declaredType="rad/s in deg/s" min="0.0" max="1000.0" start="0.17453292519943295"/>
    <Float64 name="rho" valueReference="13" description="Water density ρ of the elevator moment [as the plant's rho]." causality="parameter" variability="fixed" initial="exact" declaredType="kg/m3" min="0.0" max="20000.0" start="1000.0"/>
    <Float64 name="S_ref" valueReference="14" description="Reference area S of the elevator moment [paper Table 4, as the plant's S_ref]." causality="parameter" variability="fixed" initial="exact" declaredType="m2" min="0.0" max="1000.0" start="1.7671"/>
    <Float64 name="l_ref" valueReference="15" description="Reference length l of the elevator moment [paper Table 4, as the plant's l_ref]." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="0.0" max="1000.0" start="5.0"/>
    <Float64 name="C_Mdelta" valueReference="16" description="Elevator pitch-moment coefficient per rad of deflection: M = ½ρU²S l C_Mdelta δ [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="1/rad" min="-10.0" max="10.0" start="0.5"/>
    <Float64 name="depth_cmd" valueReference="17" description="Depth command (depth below the surface, positive down)." causality="input" variability="continuous" declaredType="m" min="-1000.0" max="12000.0" start="0.0"/>
    <Float64 name="eta_cmd" valueReference="18" description="Pitch command; with the depth loop on, the pitch (e.g. the trim) its correction is added to." causality="input" variability="continuous" declaredType="rad in deg" min="-3.141592653589793" max="3.141592653589793" start="0.0"/>
    <Float64 name="eta" valueReference="19" description="UUV pitch η (the plant's eta; unwrapped, so any finite angle)." causality="input" variability="continuous" declaredType="rad in deg" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="etad" valueReference="20" description="UUV pitch rate η̇ (the plant's etad)." causality="input" variability="continuous" declaredType="rad/s in deg/s" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="y_u" valueReference="21" description="UUV vertical position in A, up positive (depth = −y_u; the plant's y_u)." causality="input" variability="continuous" declaredType="m" min="-100000.0" max="100000.0" start="0.0"/>
    <Float64 name="vx_u" valueReference="22" description="UUV horizontal velocity in A (the plant's vx_u)." causality="input" variability="continuous" declaredType="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="vy_u" valueReference="23" description="UUV vertical velocity in A, up positive (the depth rate is −vy_u)." causality="input" variability="continuous" declaredType="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    <Float64 name="M_trim" valueReference="24" description="Trim moment feedforward (the plant's M_elev_trim)." causality="input" variability="continuous" declaredType="N.m" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Int32 name="phase" valueReference="25" description="Phase: 0, 1 before separation (gains *_pre), 2 after (gains *_post)." causality="input" variability="discrete" min="0" max="2" start="0"/>
    <Float64 name="M_elev" valueReference="26" description="Elevator moment M_trim + 0.5 rho U^2 S_ref l_ref C_Mdelta delta" causality="output" variability="continuous" declaredType="N.m"/>
    <Float64 name="delta" valueReference="27" description="Elevator deflection δ (held between samples)." causality="output" variability="continuous" declaredType="rad in deg"/>
    <Boolean name="saturated" valueReference="28" description="Deflection or rate limit active at the last sample." causality="output" variability="discrete"/>
    <Float64 name="eta_cmd_out" valueReference="29" description="Pitch command in effect at the last sample (eta_cmd plus the depth loop's correction)." causality="output" variability="continuous" declaredType="rad in deg"/>
    <Float64 name="f_sep" valueReference="30" description="Separation force from the launcher (ejection and tank feedforwards)." causality="input" variability="continuous" declaredType="N" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Float64 name="ff_moment_arm" valueReference="31" description="Ejection feedforward: the moment the separation force exerts on the UUV per N of `f_sep`, nose-up positive (0: off)." causality="parameter" variability="fixed" initial="exact" declaredType="m" min="-100.0" max="100.0" start="0.0"/>
    <Float64 name="kd_depth" valueReference="32" description="Depth loop D gain: pitch command per m/s of depth-error rate [assumed: off]." causality="parameter" variability="fixed" initial="exact" declaredType="s.rad/m" min="-100.0" max="100.0" start="0.0"/>
    <Boolean name="tank_loop_enabled" valueReference="33" description="The tank loop commands q_ballast (false: q_ballast = 0)." causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="kp_tank" valueReference="34" description="Tank loop P gain: water wanted per m of depth error (+ floods when too shallow)." causality="parameter" variability="fixed" initial="exact" declaredType="kg/m" min="-1000000.0" max="1000000.0" start="0.0"/>
    <Float64 name="ki_tank" valueReference="35" description="Tank loop I gain: water wanted per m s of integrated depth error." causality="parameter" variability="fixed" initial="exact" declaredType="kg/(m.s)" min="-1000000.0" max="1000000.0" start="0.0"/>
    <Float64 name="kd_tank" valueReference="36" description="Tank loop D gain: water wanted per m/s of depth-error rate." causality="parameter" variability="fixed" initial="exact" declaredType="kg.s/m" min="-1000000.0" max="1000000.0" start="0.0"/>
    <Float64 name="q_max" valueReference="37" description="Largest tank flow commanded (set it to the plant's q_max)." causality="parameter" variability="fixed" initial="exact" declaredType="kg/s" min="0.0" max="1000000.0" start="200.0"/>
    <Float64 name="tank_ff_mass" valueReference="38" description="Tank feedforward: water wanted once f_sep &gt; 0, e.g. the TMV's mass (0: off)." causality="parameter" variability="fixed" initial="exact" declaredType="kg" min="0.0" max="100000000.0" start="0.0"/>
    <Float64 name="q_ballast" valueReference="39" description="Commanded tank flow, + floods (the plant's q_ballast input)." causality="output" variability="continuous" declaredType="kg/s"/>
    <Boolean name="tank_saturated" valueReference="40" description="Tank command at ±q_max at the last sample with the loop asking for more." causality="output" variability="discrete"/>
    <Float64 name="m_ballast" valueReference="41" description="Water in the plant's compensating tank (the plant's m_ballast)." causality="input" variability="continuous" declaredType="kg" min="0.0" max="100000000.0" start="0.0"/>
    <Float64 name="tank_time_constant" valueReference="42" description="Time constant from the water wanted to the flow (at least sample_period)." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="1000.0" start="0.5"/>
    <Float64 name="k_delta" valueReference="43" description="Elevator authority: moment per rad of deflection at the current inputs' speed" causality="output" variability="continuous" declaredType="N.m/rad"/>
    <Float64 name="delta_cmd" valueReference="44" description="Deflection the control law asked for at the last sample, before the limits." causality="output" variability="continuous" declaredType="rad in deg"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="26" dependencies="24 22 23"/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="39" dependencies=""/>
    <Output valueReference="40" dependencies=""/>
    <Output valueReference="43" dependencies="22 23"/>
    <Output valueReference="44" dependencies=""/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="39"/>
    <InitialUnknown valueReference="40"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
  </ModelStructure>
</fmiModelDescription>
