<?xml version="1.0" encoding="UTF-8"?>
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="WB1" from="W" to="B1" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B1W" from="B1" to="W" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B1B2" from="B1" to="B2" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B2B1" from="B2" to="B1" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B2B3" from="B2" to="B3" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B3B2" from="B3" to="B2" type="boulevard" name="Harbour Boulevard"/>
    <edge id="B3E" from="B3" to="E" type="boulevard" name="Harbour Boulevard"/>
    <edge id="EB3" from="E" to="B3" type="boulevard" name="Harbour Boulevard"/>
    <edge id="N1B1" from="N1" to="B1" type="street" name="Mill Lane"/>
    <edge id="B1N1" from="B1" to="N1" type="street" name="Mill Lane"/>
    <edge id="B1S1" from="B1" to="S1" type="street" name="Mill Lane"/>
    <edge id="S1B1" from="S1" to="B1" type="street" name="Mill Lane"/>
    <edge id="N2B2" from="N2" to="B2" type="street" name="Quay Street"/>
    <edge id="B2N2" from="B2" to="N2" type="street" name="Quay Street"/>
    <edge id="B2S2" from="B2" to="S2" type="street" name="Quay Street"/>
    <edge id="S2B2" from="S2" to="B2" type="street" name="Quay Street"/>
    <edge id="N3B3" from="N3" to="B3" type="street" name="Rope Walk"/>
    <edge id="B3N3" from="B3" to="N3" type="street" name="Rope Walk"/>
    <edge id="B3S3" from="B3" to="S3" type="street" name="Rope Walk"/>
    <edge id="S3B3" from="S3" to="B3" type="street" name="Rope Walk"/>
</edges>
