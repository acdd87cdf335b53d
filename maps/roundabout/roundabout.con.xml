<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane use on the Grand Avenue left-turn bays, then pedestrian crossings. Crossings are listed explicitly (crossings.guess is off): at T1/T2 they are
     signalised, elsewhere they are zebra crossings (priority="1"). No crossings at the ring
     nodes themselves, so queues at the yield line do not block pedestrians. -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <!-- Grand Avenue approaches to T1/T2: lane 1 right + straight, lanes 2-3 straight, lane 4 (bay) left only.
         Lane 0 is the sidewalk. -->
    <connection from="AWT1t" to="T1S1" fromLane="1" toLane="1"/>
    <connection from="AWT1t" to="T1T2" fromLane="1" toLane="1"/>
    <connection from="AWT1t" to="T1T2" fromLane="2" toLane="2"/>
    <connection from="AWT1t" to="T1T2" fromLane="3" toLane="3"/>
    <connection from="AWT1t" to="T1RSa" fromLane="4" toLane="1"/>
    <connection from="T2T1t" to="T1RSa" fromLane="1" toLane="1"/>
    <connection from="T2T1t" to="T1AW" fromLane="1" toLane="1"/>
    <connection from="T2T1t" to="T1AW" fromLane="2" toLane="2"/>
    <connection from="T2T1t" to="T1AW" fromLane="3" toLane="3"/>
    <connection from="T2T1t" to="T1S1" fromLane="4" toLane="1"/>
    <connection from="T1T2t" to="T2S2" fromLane="1" toLane="1"/>
    <connection from="T1T2t" to="T2AE" fromLane="1" toLane="1"/>
    <connection from="T1T2t" to="T2AE" fromLane="2" toLane="2"/>
    <connection from="T1T2t" to="T2AE" fromLane="3" toLane="3"/>
    <connection from="T1T2t" to="T2X" fromLane="4" toLane="1"/>
    <connection from="AET2t" to="T2X" fromLane="1" toLane="1"/>
    <connection from="AET2t" to="T2T1" fromLane="1" toLane="1"/>
    <connection from="AET2t" to="T2T1" fromLane="2" toLane="2"/>
    <connection from="AET2t" to="T2T1" fromLane="3" toLane="3"/>
    <connection from="AET2t" to="T2S2" fromLane="4" toLane="1"/>
    <!-- signalised junction T1: all four arms -->
    <crossing node="T1" edges="T1RSa RSaT1"/>
    <crossing node="T1" edges="T1T2 T2T1t"/>
    <crossing node="T1" edges="T1S1 S1T1"/>
    <crossing node="T1" edges="T1AW AWT1t"/>
    <!-- signalised junction T2: all four arms -->
    <crossing node="T2" edges="T2X XT2"/>
    <crossing node="T2" edges="T2AE AET2t"/>
    <crossing node="T2" edges="T2S2 S2T2"/>
    <crossing node="T2" edges="T2T1 T1T2t"/>
    <!-- zebra crossings (pedestrians have priority) on each roundabout arm, ring side -->
    <crossing node="RSa" edges="RSaRS RSRSa" priority="1"/>
    <crossing node="REa" edges="REaRE REREa" priority="1"/>
    <crossing node="RNa" edges="RNaRN RNRNa" priority="1"/>
    <crossing node="RWa" edges="RWaRW RWRWa" priority="1"/>
    <!-- zebra crossings at the Park Road / Station Road T -->
    <crossing node="X" edges="XT2 T2X" priority="1"/>
    <crossing node="X" edges="XXE XEX" priority="1"/>
</connections>
