<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Autopilot" guid="{6da4d021-0cb5-f875-39ff-35c6307a64db}" description="Sampled pitch/depth autopilot (PID with anti-windup) with a rate- and position-limited elevator" generationTool="fmu-autopilot 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Autopilot" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error or fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="sample_period" valueReference="0" description="Controller sample period (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000000.0" max="1000000000.0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="kp_pitch_pre" valueReference="1" description="Pitch P gain before separation, rad/rad" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1000000000.0" max="1000000000.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="ki_pitch_pre" valueReference="2" description="Pitch I gain before separation, rad/(rad s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="-1000000000.0" max="1000000000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="kd_pitch_pre" valueReference="3" description="Pitch D gain before separation, rad/(rad/s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000000.0" max="1000000000.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="kp_pitch_post" valueReference="4" description="Pitch P gain after separation (phase 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1000000000.0" max="1000000000.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="ki_pitch_post" valueReference="5" description="Pitch I gain after separation (phase 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="-1000000000.0" max="1000000000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="kd_pitch_post" valueReference="6" description="Pitch D gain after separation (phase 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000000.0" max="1000000000.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="td_filter" valueReference="7" description="Time constant of the pitch-rate filter (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000000.0" max="1000000000.0" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="kp_depth" valueReference="8" description="Pitch command per m of depth error" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" min="-1000000000.0" max="1000000000.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="pitch_cmd_max" valueReference="9" description="Limit of the depth loop's pitch command (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000000000.0" max="1000000000.0" start="0.3490658503988659"/>
    </ScalarVariable>
    <ScalarVariable name="depth_loop_enabled" valueReference="10" description="Depth loop adds its correction to eta_cmd (false: eta_cmd alone)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="delta_max" valueReference="11" description="Deflection limit (&gt; 0; assumed 25 deg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000000000.0" max="1000000000.0" start="0.4363323129985824"/>
    </ScalarVariable>
    <ScalarVariable name="delta_rate_max" valueReference="12" description="Deflection rate limit (&gt; 0; assumed 10 deg/s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="-1000000000.0" max="1000000000.0" start="0.17453292519943295"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="13" description="Water density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="-1000000000.0" max="1000000000.0" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="S_ref" valueReference="14" description="Reference area" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="-1000000000.0" max="1000000000.0" start="1.7671"/>
    </ScalarVariable>
    <ScalarVariable name="l_ref" valueReference="15" description="Reference length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-1000000000.0" max="1000000000.0" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="C_Ldelta" valueReference="16" description="Elevator moment coefficient per rad (assumed 0.5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/rad" min="-1000000000.0" max="1000000000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="depth_cmd" valueReference="17" description="Depth command" causality="input" variability="continuous">
      <Real unit="m" min="-100000.0" max="100000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="eta_cmd" valueReference="18" description="Pitch command; with the depth loop on, the pitch (e.g. the trim) its correction is added to" causality="input" variability="continuous">
      <Real unit="rad" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="eta" valueReference="19" description="Pitch" causality="input" variability="continuous">
      <Real unit="rad" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="etad" valueReference="20" description="Pitch rate" causality="input" variability="continuous">
      <Real unit="rad/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y_u" valueReference="21" description="Vertical position (depth = -y_u)" causality="input" variability="continuous">
      <Real unit="m" min="-100000.0" max="100000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vx_u" valueReference="22" description="Horizontal speed" causality="input" variability="continuous">
      <Real unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vy_u" valueReference="23" description="Vertical speed" causality="input" variability="continuous">
      <Real unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="M_trim" valueReference="24" description="Trim moment feedforward (the plant's M_elev_trim)" causality="input" variability="continuous">
      <Real unit="N.m" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="phase" valueReference="25" description="Phase: 0, 1 before separation (gains *_pre), 2 after (gains *_post)" causality="input" variability="discrete">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_elev" valueReference="26" description="M_trim + 0.5 rho U^2 S_ref l_ref C_Ldelta delta" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="27" description="Elevator deflection (held between samples)" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="saturated" valueReference="28" description="Deflection or rate limit active at the last sample" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="eta_cmd_out" valueReference="29" description="Pitch command in effect at the last sample" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="f_sep" valueReference="30" description="Separation force from the launcher (ejection and tank feedforwards)" causality="input" variability="continuous">
      <Real unit="N" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ff_moment_arm" valueReference="31" description="Ejection feedforward: moment on the UUV per N of f_sep, nose-up + (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="kd_depth" valueReference="32" description="Pitch command per m/s of depth-error rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s.rad/m" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="tank_loop_enabled" valueReference="33" description="The tank loop commands q_ballast (false: q_ballast = 0)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="kp_tank" valueReference="34" description="Water wanted per m of depth error (+ floods when too shallow)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ki_tank" valueReference="35" description="Water wanted per m s of integrated depth error" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/(m.s)" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="kd_tank" valueReference="36" description="Water wanted per m/s of depth-error rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.s/m" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_max" valueReference="37" description="Largest tank flow commanded (&gt;= 0; set it to the plant's q_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/s" min="-1000000000.0" max="1000000000.0" start="200.0"/>
    </ScalarVariable>
    <ScalarVariable name="tank_ff_mass" valueReference="38" description="Tank feedforward: water wanted once f_sep &gt; 0, e.g. the TMV's mass (&gt;= 0; 0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_ballast" valueReference="39" description="Commanded tank flow, + floods (the plant's q_ballast input)" causality="output" variability="continuous">
      <Real unit="kg/s"/>
    </ScalarVariable>
    <ScalarVariable name="tank_saturated" valueReference="40" description="Tank command at +-q_max at the last sample" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="m_ballast" valueReference="41" description="Water in the plant's compensating tank (the plant's m_ballast)" causality="input" variability="continuous">
      <Real unit="kg" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="tank_time_constant" valueReference="42" description="Time constant from the water wanted to the flow (&gt;= sample_period)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000000.0" max="1000000000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="k_delta" valueReference="43" description="Elevator authority: moment per rad of deflection at the current inputs' speed" causality="output" variability="continuous">
      <Real unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="delta_cmd" valueReference="44" description="Deflection the control law asked for at the last sample, before the limits" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
