<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FirstOrderLag" instantiationToken="{7a8abe65-f332-7fe6-5f8f-702692d5ab66}" description="First-order lag tau*dy/dt = k*u - y (the fmi-export layer's test model)" generationTool="fmi-export-lag 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="FirstOrderLag" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit />
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="1" unit="1"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi3Discard"/>
    <Category name="logStatusError" description="Messages with status fmi3Error or fmi3Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1048576" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="tau" valueReference="0" description="Time constant τ." causality="parameter" variability="fixed" initial="exact" declaredType="s" min="0.0" max="1000000.0" start="0.5"/>
    <Float64 name="k" valueReference="1" description="Static gain k." causality="parameter" variability="fixed" initial="exact" declaredType="1" min="-1000000.0" max="1000000.0" start="2.0"/>
    <Float64 name="y0" valueReference="2" description="Initial output y0." causality="parameter" variability="fixed" initial="exact" min="-1000000000000.0" max="1000000000000.0" start="0.0"/>
    <Float64 name="u" valueReference="3" description="Input u." causality="input" variability="continuous" min="-1000000.0" max="1000000.0" start="0.0"/>
    <Float64 name="y" valueReference="4" description="Output" causality="output" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
