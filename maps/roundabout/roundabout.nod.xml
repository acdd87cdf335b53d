<?xml version="1.0" encoding="UTF-8"?>
<!-- roadschool town "roundabout": Grand Avenue (3+3 lanes, 60 km/h) runs west-east through two
     signalised junctions T1, T2; Ring Road leads north from T1 to a single-lane roundabout
     (Market Circle, radius 25 m, nodes RS/RE/RN/RW) with four arms. Grand Avenue gets a 60 m
     left-turn bay (4th lane, in the median) before T1 and T2; nodes "<edge>t" start the bays. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="AW" x="-600" y="0" type="priority" fringe="outer"/> <!-- west end of the arterial (fringe) -->
    <node id="T1" x="-200" y="0" type="traffic_light"/> <!-- arterial / Ring Road south arm, signalised -->
    <node id="T2" x="300" y="0" type="traffic_light"/> <!-- arterial / Station Road, signalised -->
    <node id="AE" x="700" y="0" type="priority" fringe="outer"/> <!-- east end of the arterial (fringe) -->
    <node id="S1" x="-200" y="-300" type="priority" fringe="outer"/> <!-- south fringe below T1 -->
    <node id="S2" x="300" y="-300" type="priority" fringe="outer"/> <!-- south fringe below T2 -->
    <node id="RS" x="-200" y="275" type="priority"/> <!-- roundabout, south entry -->
    <node id="RE" x="-175" y="300" type="priority"/> <!-- roundabout, east entry -->
    <node id="RN" x="-200" y="325" type="priority"/> <!-- roundabout, north entry -->
    <node id="RW" x="-225" y="300" type="priority"/> <!-- roundabout, west entry -->
    <node id="WF" x="-550" y="300" type="priority" fringe="outer"/> <!-- west fringe of the roundabout -->
    <node id="NF" x="-200" y="600" type="priority" fringe="outer"/> <!-- north fringe of the roundabout -->
    <node id="RSa" x="-200" y="250" type="priority"/> <!-- south arm: zebra crossing 25 m before the ring -->
    <node id="REa" x="-150" y="300" type="priority"/> <!-- east arm: zebra crossing -->
    <node id="RNa" x="-200" y="350" type="priority"/> <!-- north arm: zebra crossing -->
    <node id="RWa" x="-250" y="300" type="priority"/> <!-- west arm: zebra crossing -->
    <node id="X" x="300" y="300" type="priority"/> <!-- T: Park Road / Station Road, Station Road yields -->
    <node id="XE" x="700" y="300" type="priority" fringe="outer"/> <!-- east fringe of Park Road -->
    <node id="AWT1t" x="-260" y="0" type="priority"/> <!-- start of the left-turn bay towards T1 -->
    <node id="T1T2t" x="240" y="0" type="priority"/> <!-- start of the left-turn bay towards T2 -->
    <node id="T2T1t" x="-140" y="0" type="priority"/> <!-- start of the left-turn bay towards T1 -->
    <node id="AET2t" x="360" y="0" type="priority"/> <!-- start of the left-turn bay towards T2 -->
</nodes>
