<?xml version="1.0" encoding="UTF-8"?>
<!-- Mainline edges EB0..EB4 / WB0..WB4 (3 lanes); suffix d = 4-lane section with the deceleration
     lane before an off-ramp, suffix a = 4-lane section with the acceleration lane after an on-ramp.
     Ramps: EBoffA, EBonA, WBoffA, WBonA (and ...B). Ramps use spreadType center so that their lane
     lines up with lane 0 of the 4-lane sections. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="EB0" from="EBw" to="EBdA" type="motorway"/>
    <edge id="EB0d" from="EBdA" to="EBxA" type="motorway" numLanes="4"/>
    <edge id="EB1" from="EBxA" to="EBmA" type="motorway"/>
    <edge id="EB1a" from="EBmA" to="EBtA" type="motorway" numLanes="4"/>
    <edge id="EB2" from="EBtA" to="EBdB" type="motorway"/>
    <edge id="EB2d" from="EBdB" to="EBxB" type="motorway" numLanes="4"/>
    <edge id="EB3" from="EBxB" to="EBmB" type="motorway"/>
    <edge id="EB3a" from="EBmB" to="EBtB" type="motorway" numLanes="4"/>
    <edge id="EB4" from="EBtB" to="EBe" type="motorway"/>
    <edge id="WB0" from="WBe" to="WBdB" type="motorway"/>
    <edge id="WB0d" from="WBdB" to="WBxB" type="motorway" numLanes="4"/>
    <edge id="WB1" from="WBxB" to="WBmB" type="motorway"/>
    <edge id="WB1a" from="WBmB" to="WBtB" type="motorway" numLanes="4"/>
    <edge id="WB2" from="WBtB" to="WBdA" type="motorway"/>
    <edge id="WB2d" from="WBdA" to="WBxA" type="motorway" numLanes="4"/>
    <edge id="WB3" from="WBxA" to="WBmA" type="motorway"/>
    <edge id="WB3a" from="WBmA" to="WBtA" type="motorway" numLanes="4"/>
    <edge id="WB4" from="WBtA" to="WBw" type="motorway"/>
    <edge id="ASfAS" from="ASf" to="AS" type="local"/>
    <edge id="ASASf" from="AS" to="ASf" type="local"/>
    <edge id="ANANf" from="AN" to="ANf" type="local"/>
    <edge id="ANfAN" from="ANf" to="AN" type="local"/>
    <edge id="ASAN" from="AS" to="AN" type="local" shape="1200,-100,0 1200,-50,5.5 1200,50,5.5 1200,100,0"/>
    <edge id="ANAS" from="AN" to="AS" type="local" shape="1200,100,0 1200,50,5.5 1200,-50,5.5 1200,-100,0"/>
    <edge id="EBoffA" from="EBxA" to="AS" type="ramp" shape="950,-15.12 978.03,-16.79 1002.55,-21.41 1024.22,-28.39 1043.7,-37.13 1061.66,-47.05 1078.75,-57.56 1095.63,-68.07 1112.96,-78 1131.41,-86.74 1151.62,-93.71 1174.27,-98.33 1200,-100"/>
    <edge id="EBonA" from="AS" to="EBmA" type="ramp" shape="1200,-100 1225.73,-98.33 1248.38,-93.71 1268.59,-86.74 1287.04,-78 1304.37,-68.07 1321.25,-57.56 1338.34,-47.05 1356.3,-37.13 1375.78,-28.39 1397.45,-21.41 1421.97,-16.79 1450,-15.12"/>
    <edge id="WBoffA" from="WBxA" to="AN" type="ramp" shape="1450,15.12 1421.97,16.79 1397.45,21.41 1375.78,28.39 1356.3,37.13 1338.34,47.05 1321.25,57.56 1304.37,68.07 1287.04,78 1268.59,86.74 1248.38,93.71 1225.73,98.33 1200,100"/>
    <edge id="WBonA" from="AN" to="WBmA" type="ramp" shape="1200,100 1174.27,98.33 1151.62,93.71 1131.41,86.74 1112.96,78 1095.63,68.07 1078.75,57.56 1061.66,47.05 1043.7,37.13 1024.22,28.39 1002.55,21.41 978.03,16.79 950,15.12"/>
    <edge id="BSfBS" from="BSf" to="BS" type="local"/>
    <edge id="BSBSf" from="BS" to="BSf" type="local"/>
    <edge id="BNBNf" from="BN" to="BNf" type="local"/>
    <edge id="BNfBN" from="BNf" to="BN" type="local"/>
    <edge id="BSBN" from="BS" to="BN" type="local" shape="2400,-100,0 2400,-50,5.5 2400,50,5.5 2400,100,0"/>
    <edge id="BNBS" from="BN" to="BS" type="local" shape="2400,100,0 2400,50,5.5 2400,-50,5.5 2400,-100,0"/>
    <edge id="EBoffB" from="EBxB" to="BS" type="ramp" shape="2150,-15.12 2178.03,-16.79 2202.55,-21.41 2224.22,-28.39 2243.7,-37.13 2261.66,-47.05 2278.75,-57.56 2295.63,-68.07 2312.96,-78 2331.41,-86.74 2351.62,-93.71 2374.27,-98.33 2400,-100"/>
    <edge id="EBonB" from="BS" to="EBmB" type="ramp" shape="2400,-100 2425.73,-98.33 2448.38,-93.71 2468.59,-86.74 2487.04,-78 2504.37,-68.07 2521.25,-57.56 2538.34,-47.05 2556.3,-37.13 2575.78,-28.39 2597.45,-21.41 2621.97,-16.79 2650,-15.12"/>
    <edge id="WBoffB" from="WBxB" to="BN" type="ramp" shape="2650,15.12 2621.97,16.79 2597.45,21.41 2575.78,28.39 2556.3,37.13 2538.34,47.05 2521.25,57.56 2504.37,68.07 2487.04,78 2468.59,86.74 2448.38,93.71 2425.73,98.33 2400,100"/>
    <edge id="WBonB" from="BN" to="WBmB" type="ramp" shape="2400,100 2374.27,98.33 2351.62,93.71 2331.41,86.74 2312.96,78 2295.63,68.07 2278.75,57.56 2261.66,47.05 2243.7,37.13 2224.22,28.39 2202.55,21.41 2178.03,16.79 2150,15.12"/>
</edges>
