<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Launcher" guid="{af408110-6792-1f23-7657-3e581d151164}" description="Separation force f_sep(t) of the launch tube: one rectangular, half-sine, trapezoid or tabulated pulse" generationTool="fmu-launcher 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Launcher" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error or fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="shape" valueReference="0" description="Pulse shape: rectangular (the paper's), half-sine, trapezoid, or the table resources/pulse_table.csv (time [s] since the start, force [N]; piecewise-linear). (0 rectangular, 1 half_sine, 2 trapezoid, 3 table)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pulse_force" valueReference="1" description="Peak force F, at most the plant's f_sep bound [paper Table 3: the k_m = 5 pulse, 145600 N]." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" max="100000000.0" start="145600.0"/>
    </ScalarVariable>
    <ScalarVariable name="pulse_duration" valueReference="2" description="Pulse duration T (shape 3: the table's last time instead) [paper Table 3: 0.06 s]." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1000.0" start="0.06"/>
    </ScalarVariable>
    <ScalarVariable name="rise_time" valueReference="3" description="Ramp time r of the trapezoid (2 r &lt;= T) [assumed]." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1000.0" start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="fire_time" valueReference="4" description="The pulse fires at this time; a time before the start time disables the timer [paper §4.1: after 0.3 s of steady cruise]; within ±1e6 s (11 days)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-1000000.0" max="1000000.0" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="fire" valueReference="5" description="A rising edge at a communication point fires the pulse there (if not yet fired)." causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="f_ext" valueReference="6" description="Additional force summed into f_sep (within the plant's f_sep range)." causality="input" variability="continuous">
      <Real unit="N" min="-100000000.0" max="100000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="f_sep" valueReference="7" description="Separation force at the end of the step (right-continuous at the pulse edges)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="impulse" valueReference="8" description="Impulse delivered so far: the exact integral of f_sep" causality="output" variability="continuous">
      <Real unit="N.s"/>
    </ScalarVariable>
    <ScalarVariable name="fired" valueReference="9" description="Whether the pulse has fired" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="pulse_start_time" valueReference="10" description="Start of the pulse (fire_time until it fires); land a communication point here" causality="output" variability="discrete">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="pulse_end_time" valueReference="11" description="End of the pulse (pulse_start_time + its duration); land a communication point here" causality="output" variability="discrete">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
