<?xml version="1.0" encoding="UTF-8"?>
<!-- roadschool town "boulevard": Harbour Boulevard (3+3 lanes, 50 km/h) runs west-east through a
     signalised junction B1, an unsignalised one B2 (the boulevard has the right of way; the side
     streets stop) and a signalised B3; one-lane side streets lead north and south from each. Made for
     the multi-modal suite: a car standing on the middle lane can be passed on the left or the right. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="W"  x="-700" y="0" type="priority" fringe="outer"/>
    <node id="B1" x="-250" y="0" type="traffic_light"/>
    <node id="B2" x="200"  y="0" type="priority_stop"/>
    <node id="B3" x="650"  y="0" type="traffic_light"/>
    <node id="E"  x="1100" y="0" type="priority" fringe="outer"/>
    <node id="N1" x="-250" y="250" type="priority" fringe="outer"/>
    <node id="S1" x="-250" y="-250" type="priority" fringe="outer"/>
    <node id="N2" x="200"  y="250" type="priority" fringe="outer"/>
    <node id="S2" x="200"  y="-250" type="priority" fringe="outer"/>
    <node id="N3" x="650"  y="250" type="priority" fringe="outer"/>
    <node id="S3" x="650"  y="-250" type="priority" fringe="outer"/>
</nodes>
