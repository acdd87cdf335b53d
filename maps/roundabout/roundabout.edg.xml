<?xml version="1.0" encoding="UTF-8"?>
<!-- Edge "UV" runs from node U to node V; Grand Avenue edges "UVt" are the 4-lane bay sections
     (shapes offset +-1.625 m from the street axis so the bay lane sits in the median). The ring edges run counter-clockwise
     (RS -> RE -> RN -> RW -> RS); the <roundabout> element makes entering traffic yield. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="S1T1" from="S1" to="T1" type="local" name="Ring Road"/>
    <edge id="T1S1" from="T1" to="S1" type="local" name="Ring Road"/>
    <edge id="T1RSa" from="T1" to="RSa" type="local" name="Ring Road"/>
    <edge id="RSaT1" from="RSa" to="T1" type="local" name="Ring Road"/>
    <edge id="RSaRS" from="RSa" to="RS" type="local" name="Ring Road"/>
    <edge id="RSRSa" from="RS" to="RSa" type="local" name="Ring Road"/>
    <edge id="S2T2" from="S2" to="T2" type="local" name="Station Road"/>
    <edge id="T2S2" from="T2" to="S2" type="local" name="Station Road"/>
    <edge id="T2X" from="T2" to="X" type="local" name="Station Road"/>
    <edge id="XT2" from="X" to="T2" type="local" name="Station Road"/>
    <edge id="REREa" from="RE" to="REa" type="local" name="Park Road"/>
    <edge id="REaRE" from="REa" to="RE" type="local" name="Park Road"/>
    <edge id="REaX" from="REa" to="X" type="local" name="Park Road"/>
    <edge id="XREa" from="X" to="REa" type="local" name="Park Road"/>
    <edge id="XXE" from="X" to="XE" type="local" name="Park Road"/>
    <edge id="XEX" from="XE" to="X" type="local" name="Park Road"/>
    <edge id="RWRWa" from="RW" to="RWa" type="local" name="West Lane"/>
    <edge id="RWaRW" from="RWa" to="RW" type="local" name="West Lane"/>
    <edge id="RWaWF" from="RWa" to="WF" type="local" name="West Lane"/>
    <edge id="WFRWa" from="WF" to="RWa" type="local" name="West Lane"/>
    <edge id="RNRNa" from="RN" to="RNa" type="local" name="North Lane"/>
    <edge id="RNaRN" from="RNa" to="RN" type="local" name="North Lane"/>
    <edge id="RNaNF" from="RNa" to="NF" type="local" name="North Lane"/>
    <edge id="NFRNa" from="NF" to="RNa" type="local" name="North Lane"/>
    <edge id="AWT1" from="AW" to="AWT1t" type="arterial" name="Grand Avenue" shape="-600,-1.62 -260,-1.62"/>
    <edge id="AWT1t" from="AWT1t" to="T1" type="arterial" numLanes="4" name="Grand Avenue" shape="-260,1.62 -200,1.62"/>
    <edge id="T1AW" from="T1" to="AW" type="arterial" name="Grand Avenue" shape="-200,1.62 -600,1.62"/>
    <edge id="T1T2" from="T1" to="T1T2t" type="arterial" name="Grand Avenue" shape="-200,-1.62 240,-1.62"/>
    <edge id="T1T2t" from="T1T2t" to="T2" type="arterial" numLanes="4" name="Grand Avenue" shape="240,1.62 300,1.62"/>
    <edge id="T2T1" from="T2" to="T2T1t" type="arterial" name="Grand Avenue" shape="300,1.62 -140,1.62"/>
    <edge id="T2T1t" from="T2T1t" to="T1" type="arterial" numLanes="4" name="Grand Avenue" shape="-140,-1.62 -200,-1.62"/>
    <edge id="T2AE" from="T2" to="AE" type="arterial" name="Grand Avenue" shape="300,-1.62 700,-1.62"/>
    <edge id="AET2" from="AE" to="AET2t" type="arterial" name="Grand Avenue" shape="700,1.62 360,1.62"/>
    <edge id="AET2t" from="AET2t" to="T2" type="arterial" numLanes="4" name="Grand Avenue" shape="360,-1.62 300,-1.62"/>
    <edge id="RSRE" from="RS" to="RE" type="ring" name="Market Circle" shape="-200,275 -195.66,275.38 -191.45,276.51 -187.5,278.35 -183.93,280.85 -180.85,283.93 -178.35,287.5 -176.51,291.45 -175.38,295.66 -175,300"/>
    <edge id="RERN" from="RE" to="RN" type="ring" name="Market Circle" shape="-175,300 -175.38,304.34 -176.51,308.55 -178.35,312.5 -180.85,316.07 -183.93,319.15 -187.5,321.65 -191.45,323.49 -195.66,324.62 -200,325"/>
    <edge id="RNRW" from="RN" to="RW" type="ring" name="Market Circle" shape="-200,325 -204.34,324.62 -208.55,323.49 -212.5,321.65 -216.07,319.15 -219.15,316.07 -221.65,312.5 -223.49,308.55 -224.62,304.34 -225,300"/>
    <edge id="RWRS" from="RW" to="RS" type="ring" name="Market Circle" shape="-225,300 -224.62,295.66 -223.49,291.45 -221.65,287.5 -219.15,283.93 -216.07,280.85 -212.5,278.35 -208.55,276.51 -204.34,275.38 -200,275"/>
    <roundabout nodes="RS RE RN RW" edges="RSRE RERN RNRW RWRS"/>
</edges>
