<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Launcher" instantiationToken="{22960aec-889c-645b-f112-0c91ea579331}" description="Separation force f_sep(t) of the launch tube: one rectangular, half-sine, trapezoid or tabulated pulse" generationTool="fmu-launcher 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Launcher" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.s">
      <BaseUnit kg="1" m="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="N" unit="N"/>
    <Float64Type name="N.s" unit="N.s"/>
    <EnumerationType name="shapeType">
      <Item name="rectangular" value="0"/>
      <Item name="half_sine" value="1"/>
      <Item name="trapezoid" value="2"/>
      <Item name="table" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi3Discard"/>
    <Category name="logStatusError" description="Messages with status fmi3Error or fmi3Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1048576" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Enumeration name="shape" valueReference="0" description="Pulse shape: rectangular (the paper's), half-sine, trapezoid, or the table resources/pulse_table.csv (time [s] since the start, force [N]; piecewise-linear). (0 rectangular, 1 half_sine, 2 trapezoid, 3 table)" causality="parameter" variability="fixed" initial="exact" declaredType="shapeType" min="0" max="3" start="0"/>
    <Float64 name="pulse_force" valueReference="1" description="Peak force F, at most the plant's f_sep bound [paper Table 3: the k_m = 5 pulse, 145600 N]." causality="parameter" variability="fixed" initial="exact" declaredType="N" min="0.0" max="100000000.0" start="145600.0"/>
    <Float64 name="pulse_duration" valueReference="2" description="Pulse duration T (shape 3: the table's last time instead) [paper Table 3: 0.06 s]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="1000.0" start="0.06"/>
    <Float64 name="rise_time" valueReference="3" description="Ramp time r of the trapezoid (2 r &lt;= T) [assumed]." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="1000.0" start="0.005"/>
    <Float64 name="fire_time" valueReference="4" description="The pulse fires at this time; a time before the start time disables the timer [paper §4.1: after 0.3 s of steady cruise]; within ±1e6 s (11 days)." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="-1000000.0" max="1000000.0" start="0.3"/>
    <Boolean name="fire" valueReference="5" description="A rising edge at a communication point fires the pulse there (if not yet fired)." causality="input" variability="discrete" start="false"/>
    <Float64 name="f_ext" valueReference="6" description="Additional force summed into f_sep (within the plant's f_sep range)." causality="input" variability="continuous" declaredType="N" min="-100000000.0" max="100000000.0" start="0.0"/>
    <Float64 name="f_sep" valueReference="7" description="Separation force at the end of the step (right-continuous at the pulse edges)" causality="output" variability="continuous" declaredType="N"/>
    <Float64 name="impulse" valueReference="8" description="Impulse delivered so far: the exact integral of f_sep" causality="output" variability="continuous" declaredType="N.s"/>
    <Boolean name="fired" valueReference="9" description="Whether the pulse has fired" causality="output" variability="discrete"/>
    <Float64 name="pulse_start_time" valueReference="10" description="Start of the pulse (fire_time until it fires); land a communication point here" causality="output" variability="discrete" declaredType="s"/>
    <Float64 name="pulse_end_time" valueReference="11" description="End of the pulse (pulse_start_time + its duration); land a communication point here" causality="output" variability="discrete" declaredType="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="6"/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
  </ModelStructure>
</fmiModelDescription>
