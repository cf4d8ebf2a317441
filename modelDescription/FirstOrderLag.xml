<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FirstOrderLag" guid="{af119afd-a7ef-5b69-4e35-027361c27b3f}" description="First-order lag tau*dy/dt = k*u - y (the fmi-export layer's test model)" generationTool="fmi-export-lag 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FirstOrderLag" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit />
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error or fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="tau" valueReference="0" description="Time constant τ." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1000000.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="1" description="Static gain k." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1000000.0" max="1000000.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="2" description="Initial output y0." causality="parameter" variability="fixed" initial="exact">
      <Real min="-1000000000000.0" max="1000000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="3" description="Input u." causality="input" variability="continuous">
      <Real min="-1000000.0" max="1000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="4" description="Output" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
